// libFuzzer target: the scene reader on arbitrary bytes. Properties: never crash or hang, never raise
// anything but SceneError (with a message), and every accepted scene round-trips through its effective
// TOML unchanged.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "shock/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace granshock;
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        const Scene s = parse_scene(text, "fuzz");
        const std::string eff = effective_toml(s);
        const Scene t = parse_scene(eff, "effective");
        if (effective_toml(t) != eff) std::abort(); // the effective scene must be a fixed point
    } catch (const SceneError& e) {
        if (e.what()[0] == '\0') std::abort(); // every rejection says why
    }
    return 0;
}
