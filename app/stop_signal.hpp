#pragma once
// SIGINT / SIGTERM for long runs: the first one asks the run to stop after its batch in flight
// (which then checkpoints); a second one ends the process at once.
namespace quadtune::app {

void install_stop_handlers();
bool stop_requested();
/// The signal that asked to stop (SIGINT or SIGTERM), 0 if none.
int stop_signal();

}  // namespace quadtune::app
