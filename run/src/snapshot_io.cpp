#include "sph/snapshot_io.hpp"

#include "binary_io.hpp"

#include "sph/atomic_file.hpp"
#include "sph/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <hdf5.h>
#include <iterator>
#include <libdeflate.h>
#include <memory>
#include <type_traits>

namespace sph {
namespace {

constexpr char kMagic[8] = {'S', 'P', 'H', 'S', 'N', 'A', 'P', '1'};

} // namespace

void writeSnapshot(const std::filesystem::path& path, const Snapshot& s) {
    run::binary::Writer w;
    w.reserve(64 + s.size() * 49);
    w.raw(kMagic, 8);
    w.put(s.time);
    w.put(s.step);
    w.put(s.dx);
    w.put(s.boundary_spacing);
    w.put(s.rho0);
    w.put(s.bounds.xmin);
    w.put(s.bounds.ymin);
    w.put(s.bounds.xmax);
    w.put(s.bounds.ymax);
    w.putString<std::uint32_t>(s.case_name);
    w.putString<std::uint32_t>(s.title);
    w.put(static_cast<std::uint64_t>(s.size()));
    w.putElements(s.x);
    w.putElements(s.y);
    w.putElements(s.u);
    w.putElements(s.v);
    w.putElements(s.p);
    w.putElements(s.rho);
    w.putElements(s.kind);
    writeFileAtomic(path, w.bytes());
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
    run::binary::Reader r(std::move(data), path.string());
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
    s.case_name = r.getString<std::uint32_t>();
    s.title = r.getString<std::uint32_t>();
    // Every value is checked before it is used: the count against the bytes the file holds
    // (before anything is allocated), the header and particle values for being finite and in
    // range. A damaged snapshot is an I/O fault naming the file.
    auto damaged = [&](const std::string& what) {
        return IoError(fmt::format("{}: {}; the snapshot is damaged (re-run the case to write it "
                                   "again)",
                                   path.string(), what));
    };
    const auto n = r.get<std::uint64_t>();
    constexpr std::uint64_t kBytesPerParticle = 6 * sizeof(double) + sizeof(ParticleKind);
    if (n == 0)
        throw damaged("particle count 0");
    if (n > r.remaining() / kBytesPerParticle)
        throw damaged(fmt::format("particle count {} does not fit the {} bytes of particle data "
                                  "the file holds ({} bytes per particle: truncated, or a wrong "
                                  "count)",
                                  n, r.remaining(), kBytesPerParticle));
    if (!std::isfinite(s.time))
        throw damaged(fmt::format("time {} is not finite", s.time));
    if (s.step < 0)
        throw damaged(fmt::format("step {} is negative", s.step));
    for (const double v : {s.dx, s.boundary_spacing, s.rho0})
        if (!std::isfinite(v) || !(v > 0))
            throw damaged(fmt::format("dx {}, boundary spacing {} and rho0 {} must be finite and "
                                      "positive",
                                      s.dx, s.boundary_spacing, s.rho0));
    const Bounds& b = s.bounds;
    if (!std::isfinite(b.xmin) || !std::isfinite(b.ymin) || !std::isfinite(b.xmax) ||
        !std::isfinite(b.ymax) || !(b.xmin < b.xmax) || !(b.ymin < b.ymax))
        throw damaged(fmt::format("bounds x {}..{}, y {}..{} are not a finite rectangle", b.xmin,
                                  b.xmax, b.ymin, b.ymax));
    r.getElements(s.x, n);
    r.getElements(s.y, n);
    r.getElements(s.u, n);
    r.getElements(s.v, n);
    r.getElements(s.p, n);
    r.getElements(s.rho, n);
    r.getElements(s.kind, n);
    if (!r.atEnd())
        throw IoError(path.string() + ": trailing bytes after the snapshot data");
    const std::pair<const char*, const std::vector<double>*> arrays[] = {
        {"x", &s.x}, {"y", &s.y}, {"u", &s.u}, {"v", &s.v}, {"p", &s.p}, {"rho", &s.rho}};
    for (const auto& [name, a] : arrays)
        for (std::size_t i = 0; i < n; ++i)
            if (!std::isfinite((*a)[i]))
                throw damaged(fmt::format("particle {}: {} = {} is not finite", i, name, (*a)[i]));
    for (std::size_t i = 0; i < n; ++i)
        if (s.kind[i] != ParticleKind::Fluid && s.kind[i] != ParticleKind::Boundary)
            throw damaged(fmt::format("particle {}: kind {} (0 fluid and 1 boundary are the only "
                                      "kinds)",
                                      i, static_cast<int>(s.kind[i])));
    return s;
}

// --- VTK (docs/FORMATS.md, "VTK") ------------------------------------------------------------

namespace {

/// Uncompressed bytes per zlib block, as VTK's own writers use.
constexpr std::uint64_t kVtkBlock = 1 << 15;

/// The zlib streams of the VTK arrays, by libdeflate at its fastest level: on the dam break's 61
/// fluid files (13 MB of arrays) 0.045 s against zlib's 0.126 s at its fastest (Z_BEST_SPEED),
/// for 1 % more bytes. One compressor per thread, kept: making one allocates its tables.
libdeflate_compressor& vtkCompressor() {
    struct Free {
        void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
    };
    thread_local const std::unique_ptr<libdeflate_compressor, Free> c(
        libdeflate_alloc_compressor(1));
    if (!c)
        throw IoError("libdeflate could not allocate a compressor for the VTK arrays");
    return *c;
}

template <class T> constexpr const char* vtkType() {
    if constexpr (std::is_same_v<T, double>)
        return "Float64";
    else if constexpr (std::is_same_v<T, float>)
        return "Float32";
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return "Int64";
    else
        return "UInt8";
}

/// The <AppendedData> of a VTK XML file: each array as VTK's zlib compressor writes it, a UInt64
/// header (number of blocks, block size, size of a partial last block or 0, each block's
/// compressed size) followed by the blocks.
class AppendedData {
public:
    /// Appends `v` and returns the DataArray tag that names it (`attrs`: Name and the rest).
    template <class T> std::string array(const std::vector<T>& v, const std::string& attrs) {
        const std::size_t offset = b_.size();
        add(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(T));
        return fmt::format("<DataArray type=\"{}\" {} format=\"appended\" offset=\"{}\"/>\n",
                           vtkType<T>(), attrs, offset);
    }
    const std::string& bytes() const { return b_; }

private:
    void add(const unsigned char* data, std::uint64_t size) {
        const std::uint64_t blocks = (size + kVtkBlock - 1) / kVtkBlock;
        std::vector<std::uint64_t> header{blocks, kVtkBlock, size % kVtkBlock};
        std::string z;
        libdeflate_compressor& c = vtkCompressor();
        for (std::uint64_t k = 0; k < blocks; ++k) {
            const std::uint64_t n = std::min(kVtkBlock, size - k * kVtkBlock);
            const std::size_t bound = libdeflate_zlib_compress_bound(&c, n);
            const std::size_t at = z.size();
            z.resize(at + bound);
            const std::size_t zn =
                libdeflate_zlib_compress(&c, data + k * kVtkBlock, n, z.data() + at, bound);
            if (zn == 0)
                throw IoError("libdeflate could not compress a VTK array");
            z.resize(at + zn);
            header.push_back(zn);
        }
        b_.append(reinterpret_cast<const char*>(header.data()), header.size() * sizeof(header[0]));
        b_ += z;
    }
    std::string b_;
};

/// a[i] as T for each picked particle i.
template <class T, class A>
std::vector<T> picked(const std::vector<A>& a, const std::vector<std::size_t>& pick) {
    std::vector<T> out(pick.size());
    for (std::size_t k = 0; k < pick.size(); ++k)
        out[k] = static_cast<T>(a[pick[k]]);
    return out;
}

/// (a, b, 0) as T for each picked particle: VTK's points and vectors are 3D.
template <class T>
std::vector<T> planar(const std::vector<double>& a, const std::vector<double>& b,
                      const std::vector<std::size_t>& pick) {
    std::vector<T> out(3 * pick.size(), T(0));
    for (std::size_t k = 0; k < pick.size(); ++k) {
        out[3 * k] = static_cast<T>(a[pick[k]]);
        out[3 * k + 1] = static_cast<T>(b[pick[k]]);
    }
    return out;
}

} // namespace

void writeVtp(const std::filesystem::path& path, const Snapshot& s, ParticleKind block) {
    const std::size_t n = s.size();
    if (s.id.size() != n || !(s.h > 0))
        throw InputError(fmt::format("cannot write {}: the snapshot has {} ids for {} particles "
                                     "and smoothing length {} (a snapshot read from a .sphsnap "
                                     "file carries neither)",
                                     path.string(), s.id.size(), n, s.h));
    std::vector<std::size_t> pick;
    for (std::size_t i = 0; i < n; ++i)
        if (s.kind[i] == block)
            pick.push_back(i);
    const std::size_t m = pick.size();
    const bool fluid = block == ParticleKind::Fluid;
    const double spacing = fluid ? s.dx : s.boundary_spacing;
    std::vector<std::uint8_t> kind(m, static_cast<std::uint8_t>(block));
    std::vector<std::int64_t> cells(m), offsets(m);
    for (std::size_t k = 0; k < m; ++k) {
        cells[k] = static_cast<std::int64_t>(k);
        offsets[k] = static_cast<std::int64_t>(k + 1);
    }

    AppendedData app;
    std::string b = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
                    "byte_order=\"LittleEndian\" header_type=\"UInt64\" "
                    "compressor=\"vtkZLibDataCompressor\">\n<PolyData>\n<FieldData>\n";
    b += app.array(std::vector<double>{s.time}, "Name=\"TimeValue\" NumberOfTuples=\"1\"");
    b += "</FieldData>\n";
    b += fmt::format("<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" "
                     "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                     m, m);
    b += fluid ? "<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n" : "<PointData>\n";
    b += app.array(picked<std::int64_t>(s.id, pick), "Name=\"id\" NumberOfComponents=\"1\"");
    b += app.array(kind, "Name=\"kind\" NumberOfComponents=\"1\"");
    b += app.array(std::vector<double>(m, s.rho0 * spacing * spacing),
                   "Name=\"mass\" NumberOfComponents=\"1\"");
    b += app.array(std::vector<double>(m, s.h), "Name=\"h\" NumberOfComponents=\"1\"");
    if (fluid) { // Float32: 7 digits, a third off the file (docs/FORMATS.md)
        b += app.array(planar<float>(s.u, s.v, pick), "Name=\"velocity\" NumberOfComponents=\"3\"");
        b += app.array(picked<float>(s.p, pick), "Name=\"pressure\" NumberOfComponents=\"1\"");
        b += app.array(picked<float>(s.rho, pick), "Name=\"density\" NumberOfComponents=\"1\"");
    }
    b += "</PointData>\n<Points>\n";
    b += app.array(planar<double>(s.x, s.y, pick), "Name=\"Points\" NumberOfComponents=\"3\"");
    b += "</Points>\n<Verts>\n";
    b += app.array(cells, "Name=\"connectivity\" NumberOfComponents=\"1\"");
    b += app.array(offsets, "Name=\"offsets\" NumberOfComponents=\"1\"");
    b += "</Verts>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
    b += app.bytes();
    b += "\n</AppendedData>\n</VTKFile>\n";
    writeFileAtomic(path, b);
}

void writeVtm(const std::filesystem::path& path, const std::string& fluid_vtp,
              const std::string& boundary_vtp) {
    writeFileAtomic(path, fmt::format("<?xml version=\"1.0\"?>\n<VTKFile "
                                      "type=\"vtkMultiBlockDataSet\" version=\"1.0\" "
                                      "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                                      "<vtkMultiBlockDataSet>\n"
                                      "<DataSet index=\"0\" name=\"fluid\" file=\"{}\"/>\n"
                                      "<DataSet index=\"1\" name=\"boundary\" file=\"{}\"/>\n"
                                      "</vtkMultiBlockDataSet>\n</VTKFile>\n",
                                      fluid_vtp, boundary_vtp));
}

PvdSeries::PvdSeries(const std::filesystem::path& path)
    : file_(
          path,
          "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
          "</Collection>\n</VTKFile>\n") {}

void PvdSeries::add(double time, const std::string& relative_file) {
    file_.append(fmt::format("<DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", time,
                             relative_file));
}

VtkSeries::VtkSeries(const std::filesystem::path& pvd, const std::string& vtk_subdir)
    : vtk_dir_(pvd.parent_path() / vtk_subdir), vtk_subdir_(vtk_subdir), pvd_(pvd) {}

void VtkSeries::add(const Snapshot& s, const std::string& name) {
    const std::string fluid = name + "_fluid.vtp";
    writeVtp(vtk_dir_ / fluid, s, ParticleKind::Fluid);
    std::vector<std::int64_t> id;
    std::vector<double> x, y;
    for (std::size_t i = 0; i < s.size(); ++i)
        if (s.kind[i] == ParticleKind::Boundary) {
            id.push_back(s.id[i]);
            x.push_back(s.x[i]);
            y.push_back(s.y[i]);
        }
    if (boundary_relisted_) {
        // Continuing a resumed series: the boundary file the kept .vtm files name is this
        // boundary (it does not change after t = 0, where every snapshot is taken).
        boundary_relisted_ = false;
        boundary_id_ = id;
        boundary_x_ = x;
        boundary_y_ = y;
    }
    if (boundary_file_.empty() || id != boundary_id_ || x != boundary_x_ || y != boundary_y_) {
        boundary_file_ = name + "_boundary.vtp";
        writeVtp(vtk_dir_ / boundary_file_, s, ParticleKind::Boundary);
        boundary_id_ = std::move(id);
        boundary_x_ = std::move(x);
        boundary_y_ = std::move(y);
    }
    writeVtm(vtk_dir_ / (name + ".vtm"), fluid, boundary_file_);
    pvd_.add(s.time, vtk_subdir_ + "/" + name + ".vtm");
}

bool VtkSeries::relist(double time, const std::string& name) {
    std::error_code ec;
    const auto vtm = vtk_dir_ / (name + ".vtm");
    if (!std::filesystem::is_regular_file(vtm, ec))
        return false;
    pvd_.add(time, vtk_subdir_ + "/" + name + ".vtm");
    // The boundary block it names goes on being named by the next snapshots, as it would have
    // in a run that was not interrupted.
    std::ifstream in(vtm);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string key = "name=\"boundary\" file=\"";
    if (const auto at = text.find(key); at != std::string::npos) {
        const auto start = at + key.size(), end = text.find('"', start);
        if (end != std::string::npos) {
            boundary_file_ = text.substr(start, end - start);
            boundary_relisted_ = true;
        }
    }
    return true;
}

} // namespace sph

// --- H5Part (docs/FORMATS.md, "H5Part snapshots") --------------------------------------------

namespace sph {
namespace {

/// An HDF5 identifier closed by its own close function when it goes out of scope.
class H5Id {
public:
    H5Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    H5Id(const H5Id&) = delete;
    H5Id& operator=(const H5Id&) = delete;
    ~H5Id() {
        if (id_ >= 0)
            close_(id_);
    }
    hid_t get() const { return id_; }
    bool ok() const { return id_ >= 0; }

private:
    hid_t id_;
    herr_t (*close_)(hid_t);
};

/// HDF5 prints its error stack to stderr by default; sphmovie reports errors itself.
void quietHdf5() {
    static const bool done = [] {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        return true;
    }();
    (void)done;
}

template <class T> hid_t h5Type() {
    if constexpr (std::is_same_v<T, double>)
        return H5T_IEEE_F64LE;
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return H5T_STD_I64LE;
    else
        return H5T_STD_I32LE;
}
template <class T> hid_t h5NativeType() {
    if constexpr (std::is_same_v<T, double>)
        return H5T_NATIVE_DOUBLE;
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return H5T_NATIVE_INT64;
    else
        return H5T_NATIVE_INT32;
}

class H5Writer {
public:
    explicit H5Writer(std::string what) : what_(std::move(what)) {}
    void check(herr_t rc, const std::string& op) const {
        if (rc < 0)
            throw IoError(fmt::format("cannot write {}: HDF5 failed to {}", what_, op));
    }
    void check(const H5Id& id, const std::string& op) const { check(id.ok() ? 0 : -1, op); }

    template <class T>
    void attribute(hid_t obj, const char* name, const T* values, hsize_t count) const {
        const H5Id space(count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr),
                         H5Sclose);
        check(space, std::string("describe attribute ") + name);
        const H5Id a(H5Acreate2(obj, name, h5Type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
        check(a, std::string("create attribute ") + name);
        check(H5Awrite(a.get(), h5NativeType<T>(), values), std::string("write attribute ") + name);
    }
    void stringAttribute(hid_t obj, const char* name, const std::string& value) const {
        const H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
        check(type, "make a string type");
        check(H5Tset_size(type.get(), std::max<std::size_t>(1, value.size())), "size a string");
        check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set UTF-8");
        const H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
        const H5Id a(H5Acreate2(obj, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
        check(a, std::string("create attribute ") + name);
        const std::string padded = value.empty() ? std::string(1, '\0') : value;
        check(H5Awrite(a.get(), type.get(), padded.data()), std::string("write attribute ") + name);
    }
    template <class T>
    void dataset(hid_t group, const char* name, const std::vector<T>& values) const {
        const hsize_t n = values.size();
        const H5Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
        check(space, std::string("describe dataset ") + name);
        // No modification time in the dataset's header (HDF5 stores one by default), so that
        // the same snapshot always gives the same bytes.
        const H5Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
        check(dcpl, "create dataset properties");
        check(H5Pset_obj_track_times(dcpl.get(), false), "turn off time stamps");
        const H5Id d(
            H5Dcreate2(group, name, h5Type<T>(), space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
            H5Dclose);
        check(d, std::string("create dataset ") + name);
        check(H5Dwrite(d.get(), h5NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
              std::string("write dataset ") + name);
    }

private:
    std::string what_;
};

constexpr const char* kH5PartFormat = "sphmovie-h5part-1";

} // namespace

void writeSnapshotH5Part(const std::filesystem::path& path, const Snapshot& s) {
    quietHdf5();
    const std::size_t n = s.size();
    if (s.id.size() != n)
        throw InputError(fmt::format("{}: the snapshot has {} particle ids for {} particles (one "
                                     "read from a .sphsnap file has none)",
                                     path.string(), s.id.size(), n));
    const H5Writer w(path.string());
    // Built in memory (HDF5's core driver, no backing file), then written atomically like every
    // other run file: a reader never sees half a file.
    const H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    w.check(fapl, "create file access properties");
    w.check(H5Pset_fapl_core(fapl.get(), std::max<std::size_t>(1 << 16, 64 * n + 4096), 0),
            "use the in-memory driver");
    const H5Id file(H5Fcreate(path.filename().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                    H5Fclose);
    w.check(file, "create the file");
    const hid_t root = file.get();
    w.stringAttribute(root, "sphmovie_format", kH5PartFormat);
    w.stringAttribute(root, "case_name", s.case_name);
    w.stringAttribute(root, "title", s.title);
    const std::int32_t dim = 2;
    w.attribute(root, "dimensionality", &dim, 1);
    w.attribute(root, "dx", &s.dx, 1);
    w.attribute(root, "boundary_spacing", &s.boundary_spacing, 1);
    w.attribute(root, "rho0", &s.rho0, 1);
    const double bounds[4] = {s.bounds.xmin, s.bounds.ymin, s.bounds.xmax, s.bounds.ymax};
    w.attribute(root, "bounds", bounds, 4);

    const H5Id step(H5Gcreate2(root, "Step#0", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    w.check(step, "create group Step#0");
    w.attribute(step.get(), "time", &s.time, 1);
    w.attribute(step.get(), "TimeValue", &s.time, 1); // ParaView's H5PartReader reads this name
    w.attribute(step.get(), "step", &s.step, 1);
    w.attribute(step.get(), "h", &s.h, 1);
    w.dataset(step.get(), "x", s.x);
    w.dataset(step.get(), "y", s.y);
    w.dataset(step.get(), "vx", s.u);
    w.dataset(step.get(), "vy", s.v);
    w.dataset(step.get(), "rho", s.rho);
    w.dataset(step.get(), "p", s.p);
    std::vector<std::int32_t> kind(n);
    std::vector<double> h(n, s.h), mass(n);
    for (std::size_t i = 0; i < n; ++i) {
        kind[i] = static_cast<std::int32_t>(s.kind[i]);
        const double d = s.kind[i] == ParticleKind::Fluid ? s.dx : s.boundary_spacing;
        mass[i] = s.rho0 * d * d;
    }
    w.dataset(step.get(), "kind", kind);
    w.dataset(step.get(), "id", s.id);
    w.dataset(step.get(), "h", h);
    w.dataset(step.get(), "mass", mass);
    w.check(H5Fflush(root, H5F_SCOPE_GLOBAL), "flush the file");
    const ssize_t size = H5Fget_file_image(root, nullptr, 0);
    w.check(size > 0 ? 0 : -1, "size the file image");
    std::string bytes(static_cast<std::size_t>(size), '\0');
    w.check(H5Fget_file_image(root, bytes.data(), bytes.size()) == size ? 0 : -1,
            "copy the file image");
    writeFileAtomic(path, bytes);
}

namespace {

class H5Reader {
public:
    explicit H5Reader(std::string path) : path_(std::move(path)) {}
    IoError damaged(const std::string& what) const {
        return IoError(fmt::format("{}: {}; the snapshot is damaged or not a sphmovie H5Part file "
                                   "(re-run the case to write it again)",
                                   path_, what));
    }
    template <class T> T attribute(hid_t obj, const char* name) const {
        const H5Id a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
        if (!a.ok())
            throw damaged(std::string("no attribute ") + name);
        const H5Id space(H5Aget_space(a.get()), H5Sclose);
        if (H5Sget_simple_extent_npoints(space.get()) != 1)
            throw damaged(std::string("attribute ") + name + " is not a single value");
        T v{};
        if (H5Aread(a.get(), h5NativeType<T>(), &v) < 0)
            throw damaged(std::string("cannot read attribute ") + name);
        return v;
    }
    std::vector<double> doubles(hid_t obj, const char* name, hssize_t count) const {
        const H5Id a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
        if (!a.ok())
            throw damaged(std::string("no attribute ") + name);
        const H5Id space(H5Aget_space(a.get()), H5Sclose);
        if (H5Sget_simple_extent_npoints(space.get()) != count)
            throw damaged(fmt::format("attribute {} does not hold {} values", name, count));
        std::vector<double> v(static_cast<std::size_t>(count));
        if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
            throw damaged(std::string("cannot read attribute ") + name);
        return v;
    }
    std::string string(hid_t obj, const char* name) const {
        const H5Id a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
        if (!a.ok())
            throw damaged(std::string("no attribute ") + name);
        const H5Id type(H5Aget_type(a.get()), H5Tclose);
        if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
            throw damaged(std::string("attribute ") + name + " is not a fixed-length string");
        const std::size_t size = H5Tget_size(type.get());
        if (size == 0 || size > (1u << 20))
            throw damaged(std::string("attribute ") + name + " has an implausible size");
        std::string v(size, '\0');
        if (H5Aread(a.get(), type.get(), v.data()) < 0)
            throw damaged(std::string("cannot read attribute ") + name);
        v.resize(std::strlen(v.c_str())); // null-padded or null-terminated
        return v;
    }
    template <class T>
    void dataset(hid_t group, const char* name, std::vector<T>& out, std::size_t n) const {
        const H5Id d(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
        if (!d.ok())
            throw damaged(std::string("no dataset Step#0/") + name);
        const H5Id space(H5Dget_space(d.get()), H5Sclose);
        if (H5Sget_simple_extent_ndims(space.get()) != 1 ||
            H5Sget_simple_extent_npoints(space.get()) != static_cast<hssize_t>(n))
            throw damaged(fmt::format("dataset Step#0/{} does not hold {} values (one per "
                                      "particle, as x)",
                                      name, n));
        // A header may claim any count: before allocating, the bytes the file stores for the
        // dataset must be able to hold it (1100:1 is beyond what deflate reaches, so a file
        // written compressed by another tool still reads).
        const double stored = static_cast<double>(H5Dget_storage_size(d.get()));
        if (static_cast<double>(n) * sizeof(T) > 1100.0 * std::max(stored, 1.0))
            throw damaged(fmt::format("dataset Step#0/{} claims {} values but the file stores "
                                      "{:.0f} bytes for it",
                                      name, n, stored));
        out.resize(n);
        if (H5Dread(d.get(), h5NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
            throw damaged(std::string("cannot read dataset Step#0/") + name);
    }
    hssize_t count(hid_t group, const char* name) const {
        const H5Id d(H5Dopen2(group, name, H5P_DEFAULT), H5Dclose);
        if (!d.ok())
            throw damaged(std::string("no dataset Step#0/") + name);
        const H5Id space(H5Dget_space(d.get()), H5Sclose);
        return H5Sget_simple_extent_npoints(space.get());
    }

private:
    std::string path_;
};

} // namespace

Snapshot readSnapshotH5Part(const std::filesystem::path& path) {
    quietHdf5();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("cannot open snapshot " + path.string() + ": " +
                      (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file"));
    if (H5Fis_hdf5(path.c_str()) <= 0)
        throw IoError(path.string() + " is not an HDF5 file (expected a .h5part snapshot)");
    const H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file.ok())
        throw IoError("cannot open snapshot " + path.string() + " (HDF5 could not open it)");
    const H5Reader r(path.string());
    const hid_t root = file.get();
    Snapshot s;
    s.case_name = r.string(root, "case_name");
    s.title = r.string(root, "title");
    s.dx = r.attribute<double>(root, "dx");
    s.boundary_spacing = r.attribute<double>(root, "boundary_spacing");
    s.rho0 = r.attribute<double>(root, "rho0");
    const auto b = r.doubles(root, "bounds", 4);
    s.bounds = Bounds{b[0], b[1], b[2], b[3]};
    const H5Id step(H5Gopen2(root, "Step#0", H5P_DEFAULT), H5Gclose);
    if (!step.ok())
        throw r.damaged("no group Step#0");
    s.time = r.attribute<double>(step.get(), "time");
    s.step = r.attribute<std::int64_t>(step.get(), "step");
    s.h = r.attribute<double>(step.get(), "h");
    const hssize_t count = r.count(step.get(), "x");
    if (count <= 0 || count > 1'000'000'000)
        throw r.damaged(fmt::format("particle count {}", count));
    const auto n = static_cast<std::size_t>(count);
    r.dataset(step.get(), "x", s.x, n);
    r.dataset(step.get(), "y", s.y, n);
    r.dataset(step.get(), "vx", s.u, n);
    r.dataset(step.get(), "vy", s.v, n);
    r.dataset(step.get(), "rho", s.rho, n);
    r.dataset(step.get(), "p", s.p, n);
    r.dataset(step.get(), "id", s.id, n);
    std::vector<std::int32_t> kind;
    r.dataset(step.get(), "kind", kind, n);
    s.kind.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        if (kind[i] != 0 && kind[i] != 1)
            throw r.damaged(fmt::format("particle {}: kind {} (0 fluid and 1 boundary are the "
                                        "only kinds)",
                                        i, kind[i]));
        s.kind[i] = static_cast<ParticleKind>(kind[i]);
    }
    if (!std::isfinite(s.time) || s.step < 0)
        throw r.damaged(
            fmt::format("time {} and step {} must be finite and not negative", s.time, s.step));
    for (const double v : {s.dx, s.boundary_spacing, s.rho0})
        if (!std::isfinite(v) || !(v > 0))
            throw r.damaged(fmt::format("dx {}, boundary spacing {} and rho0 {} must be finite "
                                        "and positive",
                                        s.dx, s.boundary_spacing, s.rho0));
    if (!std::isfinite(s.h) || s.h < 0)
        throw r.damaged(fmt::format("h {} must be finite and not negative", s.h));
    const Bounds& bb = s.bounds;
    if (!std::isfinite(bb.xmin) || !std::isfinite(bb.ymin) || !std::isfinite(bb.xmax) ||
        !std::isfinite(bb.ymax) || !(bb.xmin < bb.xmax) || !(bb.ymin < bb.ymax))
        throw r.damaged(fmt::format("bounds x {}..{}, y {}..{} are not a finite rectangle", bb.xmin,
                                    bb.xmax, bb.ymin, bb.ymax));
    const std::pair<const char*, const std::vector<double>*> arrays[] = {
        {"x", &s.x}, {"y", &s.y}, {"vx", &s.u}, {"vy", &s.v}, {"p", &s.p}, {"rho", &s.rho}};
    for (const auto& [name, a] : arrays)
        for (std::size_t i = 0; i < n; ++i)
            if (!std::isfinite((*a)[i]))
                throw r.damaged(
                    fmt::format("particle {}: {} = {} is not finite", i, name, (*a)[i]));
    return s;
}

Snapshot readAnySnapshot(const std::filesystem::path& path) {
    return path.extension() == ".h5part" ? readSnapshotH5Part(path) : readSnapshot(path);
}

} // namespace sph
