#pragma once
// What a long run needs from the command line that is not physics: progress reporting and
// cancellation-free bookkeeping. Engines call progress(fraction_done) now and then; they never print.
#include <functional>
#include <string>

namespace granshock {

struct RunControl {
    // Called with the fraction of the run done, in [0, 1]. May be empty.
    std::function<void(double)> progress;
    // MD long runs: write a restart file every N cycles (0 = never) to checkpoint_path; resume_path
    // continues from such a file.
    int checkpoint_every = 0;
    std::string checkpoint_path;
    std::string resume_path;
    void report(double f) const { if (progress) progress(f); }
};

} // namespace granshock
