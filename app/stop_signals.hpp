#pragma once
// SIGINT and SIGTERM during a run: the first asks the run to stop at the end of the current
// step (it then writes a checkpoint, finishes its movie and run.json, and exits 130 or 143); a
// second ends the process at once (the default action). Nothing written under a final name is
// lost either way: files are renamed into place whole.
#include <csignal>

namespace sph::app {

/// Installs the handlers for its lifetime and puts the previous ones back after, unless
/// keepToExit() was called.
class StopSignals {
public:
    StopSignals();
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;
    /// SIGINT or SIGTERM when one has come since construction, else 0.
    int received() const;
    /// Keeps the handlers installed after this object goes, for the rest of the process: once
    /// the run is recorded, a first signal has nothing left to stop (the process exits with the
    /// code of what run.json says), a second still ends the process at once. Without this, a
    /// signal between the previous handlers' return and the process's exit would end a
    /// completed run's process by the signal (exit 130 or 143).
    void keepToExit() { keep_ = true; }

private:
    struct sigaction old_int_ {
    }, old_term_{};
    bool keep_ = false;
};

} // namespace sph::app
