#pragma once
// Snapshot files. The binary format (.sphsnap, little-endian) is what `sphmovie render` reads back;
// the VTK PolyData (.vtp) files and their .pvd time series are for ParaView. docs/FORMATS.md
// documents both byte for byte.
#include "sph/append_file.hpp"
#include "sph/snapshot.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace sph {

void writeSnapshot(const std::filesystem::path& path, const Snapshot& s);
Snapshot readSnapshot(const std::filesystem::path& path);

/// ASCII VTK XML PolyData: points, one vertex cell each, point data velocity, pressure, density,
/// kind (0 fluid, 1 boundary).
void writeVtp(const std::filesystem::path& path, const Snapshot& s);

/// A ParaView collection (.pvd) of .vtp files, kept valid after every add: entries are appended
/// in front of the closing tags, and nothing written before is rewritten.
class PvdSeries {
public:
    explicit PvdSeries(const std::filesystem::path& path);
    void add(double time, const std::string& relative_file);

private:
    AppendFile file_;
};

} // namespace sph
