#pragma once
// What the benchmarks' own files share: the file-name form of a scene label (for their caches of MD
// ensembles) and the header of their JSON documents.
#include <string>

#include <nlohmann/json.hpp>

namespace granshock::validation {

// A file-name form of a label: what is not a letter, digit, '.', '+' or '-' becomes '_'.
inline std::string file_stem(const std::string& label) {
    std::string s = label;
    for (char& c : s)
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-'))
            c = '_';
    return s;
}

// A benchmark's JSON document: its format name and version, the granshock that wrote it, and what its
// numbers mean.
inline nlohmann::ordered_json bench_document(const char* format, nlohmann::ordered_json definitions) {
    nlohmann::ordered_json doc;
    doc["format"] = format;
    doc["format_version"] = 1;
    doc["granshock_version"] = GRANSHOCK_VERSION;
    doc["definitions"] = std::move(definitions);
    return doc;
}

} // namespace granshock::validation
