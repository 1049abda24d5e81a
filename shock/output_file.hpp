#pragma once
// Outputs are never overwritten without --force, and never left half-written: a writer writes to a
// temporary name next to the target and renames it into place only when complete (rename is atomic on
// POSIX within one filesystem). An interrupted run leaves no file that looks complete.
#include <string>

namespace granshock {

// Throws InputError if `path` exists and !force, or if its directory does not exist.
void check_output_path(const std::string& path, bool force);

class AtomicOutput {
public:
    AtomicOutput(std::string path, bool force); // checks the path (check_output_path)
    AtomicOutput(const AtomicOutput&) = delete;
    AtomicOutput& operator=(const AtomicOutput&) = delete;
    ~AtomicOutput();                            // removes the temporary if commit() never ran
    const std::string& temp_path() const { return temp_; }
    const std::string& path() const { return path_; }
    void commit();                              // renames the temporary into place
private:
    std::string path_, temp_;
    bool force_, committed_ = false;
};

} // namespace granshock
