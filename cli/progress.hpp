#pragma once
// A progress bar with ETA on stderr, drawn only when stderr is a terminal and --quiet is off. Engines
// report a fraction through RunControl; this turns it into a line redrawn at most a few times a second.
#include <chrono>
#include <string>

#include "shock/run_control.hpp"

namespace granshock::cli {

class ProgressBar {
public:
    ProgressBar(std::string label, bool quiet);
    ~ProgressBar();
    void update(double fraction);
    void finish(); // draws 100 % and ends the line, so what follows starts on its own line
    RunControl control(); // a RunControl whose progress() feeds this bar
    bool enabled() const { return enabled_; }
private:
    std::string label_;
    bool enabled_;
    std::chrono::steady_clock::time_point start_, last_;
    bool drawn_ = false;
};

} // namespace granshock::cli
