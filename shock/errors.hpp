#pragma once
// Error classes that the command line maps to exit codes: InputError (and its SceneError) is bad input
// from the user - exit code 2, one clear line; anything else is exit code 1.
#include <stdexcept>
#include <string>

namespace granshock {

class InputError : public std::runtime_error {
public:
    explicit InputError(const std::string& msg) : std::runtime_error(msg) {}
};

} // namespace granshock
