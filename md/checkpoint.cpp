#include "md/checkpoint.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "md/bytes.hpp"
#include "shock/errors.hpp"
#include "shock/output_file.hpp"

namespace granshock::md {

namespace {

constexpr char magic[8] = {'G', 'S', 'H', 'K', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t version = 3; // 2: the sampler keeps sphere-volume sums; 3: the per-cycle series
constexpr std::uint32_t byte_order = 0x01020304;
constexpr std::size_t header_size = 8 + 4 + 4 + 8 + 8;

// The first line where two scene texts differ, for the error message.
std::string first_difference(const std::string& a, const std::string& b) {
    std::istringstream sa(a), sb(b);
    std::string la, lb;
    for (int line = 1;; ++line) {
        const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
        if (!ga && !gb) return "the texts differ";
        if (!ga) la = "(end of scene)";
        if (!gb) lb = "(end of scene)";
        if (la != lb || !ga || !gb)
            return "line " + std::to_string(line) + ": checkpoint has '" + la + "', this run has '" + lb + "'";
    }
}

} // namespace

void write_checkpoint(const std::string& path, const std::string& scene_toml, const std::vector<ReplicaState>& replicas) {
    ByteWriter payload;
    payload.put_string(scene_toml);
    payload.put(static_cast<std::uint32_t>(replicas.size()));
    for (const ReplicaState& r : replicas) {
        payload.put(r.replica);
        payload.put_string(r.state);
    }
    const std::string& body = payload.bytes();
    ByteWriter head;
    for (char c : magic) head.put(c);
    head.put(version);
    head.put(byte_order);
    head.put(static_cast<std::uint64_t>(body.size()));
    head.put(fnv1a64(body.data(), body.size()));

    // Through AtomicOutput like every output: checked before, published by one rename, its temporary
    // removed on a failure or a terminating signal; the bytes reach the disk before the rename.
    AtomicOutput out(path, true);
    std::string bytes = head.bytes();
    bytes += body;
    write_durably(out, bytes.data(), bytes.size());
    out.commit();
}

std::vector<ReplicaState> read_checkpoint(const std::string& path, const std::string& scene_toml) {
    auto bad = [&](const std::string& why) -> InputError { return InputError("checkpoint " + path + ": " + why); };
    std::ifstream f(path, std::ios::binary);
    if (!f) throw bad("cannot open the file");
    const std::string data((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    if (data.size() < 8 || data.compare(0, 8, std::string(magic, 8)) != 0)
        throw bad("not a granshock MD checkpoint (no GSHKCKPT header)");
    if (data.size() < header_size) throw bad("truncated header");
    ByteReader h(data.data() + 8, header_size - 8);
    const auto ver = h.get<std::uint32_t>("version");
    const auto bom = h.get<std::uint32_t>("byte order");
    const auto len = h.get<std::uint64_t>("length");
    const auto sum = h.get<std::uint64_t>("checksum");
    if (bom != byte_order) throw bad("written on a machine of another byte order");
    if (ver != version)
        throw bad("format version " + std::to_string(ver) + ", this granshock reads version " + std::to_string(version) +
                  (ver < version ? " (written by an older granshock: run the scene again)" : ""));
    if (data.size() - header_size != len)
        throw bad("truncated or padded: header says " + std::to_string(len) + " payload bytes, file has " +
                  std::to_string(data.size() - header_size));
    const char* body = data.data() + header_size;
    if (fnv1a64(body, static_cast<std::size_t>(len)) != sum) throw bad("corrupt (checksum mismatch)");
    std::vector<ReplicaState> out;
    try {
        ByteReader r(body, static_cast<std::size_t>(len));
        const std::string scene = r.get_string("scene");
        if (scene != scene_toml)
            throw bad("written for a different scene (" + first_difference(scene, scene_toml) + ")");
        const auto k = r.get<std::uint32_t>("replica count");
        for (std::uint32_t i = 0; i < k; ++i) {
            ReplicaState s;
            s.replica = r.get<std::uint32_t>("replica index");
            s.state = r.get_string("replica state");
            out.push_back(std::move(s));
        }
        if (r.left() != 0) throw bad("trailing bytes after the last replica");
    } catch (const std::runtime_error& e) {
        if (dynamic_cast<const InputError*>(&e)) throw;
        throw bad(e.what());
    }
    return out;
}

} // namespace granshock::md
