#pragma once
// `sphmovie completion bash`: a bash completion script generated from the command line's own
// definition, so that it always lists the commands and options this binary has.
#include <string>

namespace CLI {
class App;
}

namespace sph::app {

/// The bash completion script for `app` (the top-level sphmovie command): commands, each
/// command's options, the values of --quality and `help`/`completion`, directories after -o,
/// case files, PNGs and run directories as positionals, and case keys after --set and --vary
/// (read from `sphmovie keys` when first needed). Its header says how to install it.
std::string bashCompletion(const CLI::App& app, const std::string& version);

} // namespace sph::app
