#include "diff_command.hpp"

#include "sph/error.hpp"

namespace sph::app {

// Placeholder until the image-regression work lands: refuses rather than pretending.
int diffCommand(const DiffOptions&) { throw Error("sphmovie diff is not implemented yet"); }
std::string diffHelp() { return "compare two PNG images"; }

} // namespace sph::app
