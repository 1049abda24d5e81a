#pragma once
// A table of named alternatives: every named choice of the continuum (closure sets, restitution laws,
// friction models, plate conditions, grids, integrators, limiters) is one of these. Scenes choose them
// by name, code may add more, and an unknown name is one error that names the scene key and lists the
// known ones.
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace granshock::continuum {

template <class Entry>
class NamedRegistry {
public:
    NamedRegistry(std::string key, std::string kind, std::map<std::string, Entry> builtins)
        : key_(std::move(key)), kind_(std::move(kind)), map_(std::move(builtins)) {}

    // The entry called `name`; std::invalid_argument naming the scene key and the known names otherwise.
    const Entry& at(const std::string& name) const {
        if (auto it = map_.find(name); it != map_.end()) return it->second;
        std::string known;
        for (const auto& [k, v] : map_) {
            if (!known.empty()) known += ", ";
            known += '"' + k + '"';
        }
        throw std::invalid_argument(key_ + " = \"" + name + "\": unknown " + kind_ + "; known: " + known);
    }
    void add(const std::string& name, Entry e) {
        if (name.empty() || !e) throw std::invalid_argument("register " + kind_ + ": empty name or entry");
        map_[name] = std::move(e);
    }
    std::vector<std::string> names() const { // sorted
        std::vector<std::string> n;
        for (const auto& [k, v] : map_) n.push_back(k);
        return n;
    }

private:
    std::string key_, kind_;
    std::map<std::string, Entry> map_;
};

} // namespace granshock::continuum
