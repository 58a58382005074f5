#include "sph/snapshot_io.hpp"

#include "sph/atomic_file.hpp"
#include "sph/error.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <iterator>

namespace sph {
namespace {

static_assert(std::endian::native == std::endian::little, "snapshot files are little-endian");
constexpr char kMagic[8] = {'S', 'P', 'H', 'S', 'N', 'A', 'P', '1'};

template <class T> void put(std::string& b, const T& v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
void putString(std::string& b, const std::string& s) {
    put(b, static_cast<std::uint32_t>(s.size()));
    b.append(s);
}
template <class T> void putArray(std::string& b, const std::vector<T>& a) {
    b.append(reinterpret_cast<const char*>(a.data()), a.size() * sizeof(T));
}

class Reader {
public:
    Reader(std::string data, std::string path) : d_(std::move(data)), path_(std::move(path)) {}
    template <class T> T get() {
        T v;
        need(sizeof(T));
        std::memcpy(&v, d_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
        return v;
    }
    std::string getString() {
        const auto n = get<std::uint32_t>();
        need(n);
        std::string s = d_.substr(pos_, n);
        pos_ += n;
        return s;
    }
    template <class T> void getArray(std::vector<T>& a, std::size_t n) {
        need(n * sizeof(T));
        a.resize(n);
        std::memcpy(a.data(), d_.data() + pos_, n * sizeof(T));
        pos_ += n * sizeof(T);
    }
    bool atEnd() const { return pos_ == d_.size(); }

private:
    void need(std::size_t n) const {
        if (d_.size() - pos_ < n)
            throw IoError(path_ + ": truncated snapshot file (expected " + std::to_string(n) +
                          " more bytes at offset " + std::to_string(pos_) + ")");
    }
    std::string d_;
    std::string path_;
    std::size_t pos_ = 0;
};

} // namespace

void writeSnapshot(const std::filesystem::path& path, const Snapshot& s) {
    std::string b;
    b.reserve(64 + s.size() * 49);
    b.append(kMagic, 8);
    put(b, s.time);
    put(b, s.step);
    put(b, s.dx);
    put(b, s.boundary_spacing);
    put(b, s.rho0);
    put(b, s.bounds.xmin);
    put(b, s.bounds.ymin);
    put(b, s.bounds.xmax);
    put(b, s.bounds.ymax);
    putString(b, s.case_name);
    putString(b, s.title);
    put(b, static_cast<std::uint64_t>(s.size()));
    putArray(b, s.x);
    putArray(b, s.y);
    putArray(b, s.u);
    putArray(b, s.v);
    putArray(b, s.p);
    putArray(b, s.rho);
    putArray(b, s.kind);
    writeFileAtomic(path, b);
}

Snapshot readSnapshot(const std::filesystem::path& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("cannot open snapshot " + path.string() + ": " +
                      (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw IoError("cannot open snapshot " + path.string());
    std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (data.size() < 8 || std::memcmp(data.data(), kMagic, 8) != 0)
        throw IoError(path.string() + " is not a sphmovie snapshot (bad magic; expected SPHSNAP1)");
    Reader r(std::move(data), path.string());
    (void)r.get<std::uint64_t>(); // magic
    Snapshot s;
    s.time = r.get<double>();
    s.step = r.get<std::int64_t>();
    s.dx = r.get<double>();
    s.boundary_spacing = r.get<double>();
    s.rho0 = r.get<double>();
    s.bounds.xmin = r.get<double>();
    s.bounds.ymin = r.get<double>();
    s.bounds.xmax = r.get<double>();
    s.bounds.ymax = r.get<double>();
    s.case_name = r.getString();
    s.title = r.getString();
    const auto n = r.get<std::uint64_t>();
    if (n > 1'000'000'000ULL)
        throw IoError(path.string() + ": implausible particle count " + std::to_string(n));
    r.getArray(s.x, n);
    r.getArray(s.y, n);
    r.getArray(s.u, n);
    r.getArray(s.v, n);
    r.getArray(s.p, n);
    r.getArray(s.rho, n);
    r.getArray(s.kind, n);
    if (!r.atEnd())
        throw IoError(path.string() + ": trailing bytes after the snapshot data");
    return s;
}

void writeVtp(const std::filesystem::path& path, const Snapshot& s) {
    const std::size_t n = s.size();
    std::string b;
    b.reserve(n * 120 + 1024);
    b += "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<PolyData>\n";
    b += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\">\n", n, n);
    b += "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{:.9g} {:.9g} 0\n", s.x[i], s.y[i]);
    b += "</DataArray>\n</Points>\n<Verts>\n"
         "<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{}\n", i);
    b += "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{}\n", i + 1);
    b += "</DataArray>\n</Verts>\n<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
    b += "<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" "
         "format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{:.7g} {:.7g} 0\n", s.u[i], s.v[i]);
    b += "</DataArray>\n<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{:.7g}\n", s.p[i]);
    b += "</DataArray>\n<DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{:.9g}\n", s.rho[i]);
    b += "</DataArray>\n<DataArray type=\"UInt8\" Name=\"kind\" format=\"ascii\">\n";
    for (std::size_t i = 0; i < n; ++i)
        b += fmt::format("{}\n", static_cast<int>(s.kind[i]));
    b += "</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n";
    writeFileAtomic(path, b);
}

PvdSeries::PvdSeries(const std::filesystem::path& path)
    : file_(
          path,
          "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
          "</Collection>\n</VTKFile>\n") {}

void PvdSeries::add(double time, const std::string& relative_file) {
    file_.append(fmt::format("<DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                             time, relative_file));
}

} // namespace sph
