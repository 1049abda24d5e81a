#pragma once
// Bit-exact binary serialization for restart files and for shipping replica results between MPI
// ranks. Values are stored as their raw little-endian bytes (the engine's doubles must round-trip
// exactly, or a resumed run would not be bitwise identical to an uninterrupted one); the reader
// checks every length against the data left and throws std::runtime_error naming what it was
// reading when the data runs out, so a truncated file is an error, never a crash.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace granshock::md {

class ByteWriter {
public:
    template <class T>
    void put(const T& x) {
        static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "raw bytes of a scalar only");
        const auto* p = reinterpret_cast<const char*>(&x);
        buf_.append(p, sizeof(T));
    }
    void put_string(const std::string& s) {
        put(static_cast<std::uint64_t>(s.size()));
        buf_.append(s);
    }
    template <class T>
    void put_vector(const std::vector<T>& v) {
        put(static_cast<std::uint64_t>(v.size()));
        for (const T& x : v) put(x);
    }
    const std::string& bytes() const { return buf_; }
    std::string take() { return std::move(buf_); }

private:
    std::string buf_;
};

class ByteReader {
public:
    ByteReader(const char* data, std::size_t size) : p_(data), end_(data + size) {}
    explicit ByteReader(const std::string& s) : ByteReader(s.data(), s.size()) {}
    template <class T>
    T get(const char* what) {
        static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>, "raw bytes of a scalar only");
        need(sizeof(T), what);
        T x;
        std::memcpy(&x, p_, sizeof(T));
        p_ += sizeof(T);
        return x;
    }
    template <class T>
    void get(T& x, const char* what) { x = get<T>(what); }
    std::string get_string(const char* what) {
        const auto n = get<std::uint64_t>(what);
        need(n, what);
        std::string s(p_, static_cast<std::size_t>(n));
        p_ += n;
        return s;
    }
    template <class T>
    std::vector<T> get_vector(const char* what) {
        const auto n = get<std::uint64_t>(what);
        if (n > static_cast<std::uint64_t>(end_ - p_) / sizeof(T)) truncated(what);
        std::vector<T> v(static_cast<std::size_t>(n));
        for (auto& x : v) x = get<T>(what);
        return v;
    }
    std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

private:
    void need(std::uint64_t n, const char* what) const {
        if (n > static_cast<std::uint64_t>(end_ - p_)) truncated(what);
    }
    [[noreturn]] static void truncated(const char* what) {
        throw std::runtime_error(std::string("data ends early while reading ") + what);
    }
    const char* p_;
    const char* end_;
};

// FNV-1a, 64 bits: detects a damaged restart file (not an adversary).
inline std::uint64_t fnv1a64(const char* p, std::size_t n) {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (std::size_t i = 0; i < n; ++i) {
        h ^= static_cast<unsigned char>(p[i]);
        h *= 0x100000001b3ULL;
    }
    return h;
}

} // namespace granshock::md
