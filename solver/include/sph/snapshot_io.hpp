#pragma once
// Snapshot files. The binary format (.sphsnap, little-endian) is what `sphmovie render` reads back;
// the VTK PolyData (.vtp) files and their .pvd time series are for ParaView. docs/FORMATS.md
// documents both byte for byte.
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

/// A ParaView collection (.pvd) of .vtp files, rewritten whole (atomically) on every add.
class PvdSeries {
public:
    explicit PvdSeries(std::filesystem::path path) : path_(std::move(path)) {}
    void add(double time, const std::string& relative_file);

private:
    std::filesystem::path path_;
    std::vector<std::pair<double, std::string>> entries_;
};

} // namespace sph
