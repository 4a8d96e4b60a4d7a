// Checkpoint files (HDF5): writing them atomically, and reading them back with a clear message
// for every way a file can be unusable. Layout (docs/restart.md):
//   /                    attributes format, format_version, dimension, reason, time, step, dt
//   /case/text           the case file as read (string), /case/source, /case/overrides
//   /particles/<field>   every ParticleSet field, in the solver's order
//   /solver              attributes (counters, dt history), datasets rebuild_reference and
//                        energy_budget (the work of each EnergyBudget term, then the
//                        time-integration error)
//   /output              attributes (frame / CSV schedule, summary references), frame_times,
//                        mass0, volume0
// Every numeric dataset is chunked with a Fletcher-32 checksum, so damaged data are detected on
// read instead of being restarted from.
#include "mlsph/io/checkpoint.hpp"

#include "io/hdf5_detail.hpp"
#include "io/io_detail.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <fcntl.h>
#include <unistd.h>

namespace mlsph {

namespace fs = std::filesystem;

using io_detail::QuietHdf5Errors;

namespace {

constexpr const char* format_name = "mlsph checkpoint";

herr_t collect_error(unsigned n, const H5E_error2_t* e, void* client) {
    auto* msg = static_cast<std::string*>(client);
    if (n < 2) {
        *msg += n == 0 ? " (" : "; ";
        *msg += e->desc ? e->desc : "?";
    }
    return 0;
}

/// The innermost HDF5 error messages, then clears the stack.
std::string hdf5_detail() {
    std::string d;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &d);
    H5Eclear2(H5E_DEFAULT);
    if (!d.empty())
        d += ")";
    return d;
}

class Handle {
public:
    using Closer = herr_t (*)(hid_t);
    Handle(hid_t id, Closer c) : id_(id), close_(c) {}
    ~Handle() {
        if (id_ >= 0)
            close_(id_);
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    hid_t get() const { return id_; }
    herr_t close() {
        const hid_t id = id_;
        id_ = -1;
        return close_(id);
    }

private:
    hid_t id_;
    Closer close_;
};

hid_t vl_string_type() {
    const hid_t t = H5Tcopy(H5T_C_S1);
    if (t >= 0) {
        H5Tset_size(t, H5T_VARIABLE);
        H5Tset_cset(t, H5T_CSET_UTF8);
    }
    return t;
}

// ------------------------------------------------------------------------------------------
// Writing

class Out {
public:
    explicit Out(fs::path shown) : shown_(std::move(shown)) {}

    template <class T>
    T check(T r, const std::string& what) const {
        if (r < 0)
            throw std::runtime_error("checkpoint '" + shown_.string() + "': " + what + " failed" +
                                     hdf5_detail());
        return r;
    }

    void attr(hid_t obj, const char* name, double v) const {
        raw_attr(obj, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v);
    }
    void attr(hid_t obj, const char* name, std::int64_t v) const {
        raw_attr(obj, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &v);
    }
    void attr(hid_t obj, const char* name, const std::string& v) const {
        Handle t(check(vl_string_type(), "string type"), H5Tclose);
        const char* p = v.c_str();
        raw_attr(obj, name, t.get(), t.get(), &p);
    }

    /// rows x cols (cols == 0: one-dimensional) values of mem_type at data.
    void dataset(hid_t parent, const char* name, hid_t file_type, hid_t mem_type, const void* data,
                 std::size_t rows, std::size_t cols = 0) const {
        const std::string what = std::string("dataset '") + name + "'";
        const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
        const int rank = cols == 0 ? 1 : 2;
        Handle space(check(H5Screate_simple(rank, dims, nullptr), "dataspace of " + what),
                     H5Sclose);
        Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "H5Pcreate"), H5Pclose);
        if (rows > 0) {
            const hsize_t chunk[2] = {std::min<hsize_t>(rows, 65536), dims[1]};
            check(H5Pset_chunk(dcpl.get(), rank, chunk), "chunking of " + what);
            check(H5Pset_fletcher32(dcpl.get()), "checksum of " + what);
        }
        Handle ds(check(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, dcpl.get(),
                                   H5P_DEFAULT),
                        "creating " + what),
                  H5Dclose);
        if (rows > 0)
            check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
                  "writing " + what);
        check(ds.close(), "closing " + what);
    }

    void strings(hid_t parent, const char* name, const std::vector<std::string>& v) const {
        const std::string what = std::string("dataset '") + name + "'";
        Handle t(check(vl_string_type(), "string type"), H5Tclose);
        const hsize_t dims[1] = {static_cast<hsize_t>(v.size())};
        Handle space(check(H5Screate_simple(1, dims, nullptr), "dataspace of " + what), H5Sclose);
        Handle ds(check(H5Dcreate2(parent, name, t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                   H5P_DEFAULT),
                        "creating " + what),
                  H5Dclose);
        std::vector<const char*> p;
        for (const auto& s : v)
            p.push_back(s.c_str());
        if (!p.empty())
            check(H5Dwrite(ds.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()),
                  "writing " + what);
        check(ds.close(), "closing " + what);
    }

    void string(hid_t parent, const char* name, const std::string& v) const {
        const std::string what = std::string("dataset '") + name + "'";
        Handle t(check(vl_string_type(), "string type"), H5Tclose);
        Handle space(check(H5Screate(H5S_SCALAR), "dataspace of " + what), H5Sclose);
        Handle ds(check(H5Dcreate2(parent, name, t.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                                   H5P_DEFAULT),
                        "creating " + what),
                  H5Dclose);
        const char* p = v.c_str();
        check(H5Dwrite(ds.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &p), "writing " + what);
        check(ds.close(), "closing " + what);
    }

    Handle group(hid_t parent, const char* name) const {
        return Handle(check(H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                            std::string("creating group '") + name + "'"),
                      H5Gclose);
    }

private:
    void raw_attr(hid_t obj, const char* name, hid_t file_type, hid_t mem_type,
                  const void* v) const {
        const std::string what = std::string("attribute '") + name + "'";
        Handle space(check(H5Screate(H5S_SCALAR), "dataspace of " + what), H5Sclose);
        Handle at(check(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        "creating " + what),
                  H5Aclose);
        check(H5Awrite(at.get(), mem_type, v), "writing " + what);
        check(at.close(), "closing " + what);
    }

    fs::path shown_;
};

template <int Dim>
const double* coords(const std::vector<Vec<Dim>>& v) {
    static_assert(sizeof(Vec<Dim>) == Dim * sizeof(double), "Vec<Dim> must be packed");
    return v.empty() ? nullptr : v.front().data();
}

template <int Dim>
void write_file(const fs::path& tmp, const fs::path& shown, const CheckpointCase& header,
                const SolverState<Dim>& s, const OutputState& out) {
    QuietHdf5Errors quiet;
    const Out o(shown);
    Handle fapl(o.check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate"), H5Pclose);
    o.check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), "H5Pset_fclose_degree");
    Handle f(o.check(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()),
                     "creating '" + tmp.string() + "'"),
             H5Fclose);
    o.attr(f.get(), "format", std::string(format_name));
    o.attr(f.get(), "format_version", checkpoint_format_version);
    o.attr(f.get(), "dimension", std::int64_t{Dim});
    o.attr(f.get(), "reason", header.reason);
    o.attr(f.get(), "time", s.time);
    o.attr(f.get(), "step", s.steps);
    o.attr(f.get(), "dt", s.dt);
    {
        Handle g = o.group(f.get(), "case");
        o.string(g.get(), "text", header.case_text);
        o.string(g.get(), "source", header.case_source);
        o.strings(g.get(), "overrides", header.overrides);
        o.check(g.close(), "closing group 'case'");
    }
    {
        const auto& ps = s.particles;
        const std::size_t n = static_cast<std::size_t>(ps.size());
        Handle g = o.group(f.get(), "particles");
        o.dataset(g.get(), "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, coords<Dim>(ps.position),
                  n, Dim);
        o.dataset(g.get(), "velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, coords<Dim>(ps.velocity),
                  n, Dim);
        o.dataset(g.get(), "density", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ps.density.data(), n);
        o.dataset(g.get(), "mass", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ps.mass.data(), n);
        o.dataset(g.get(), "volume", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ps.volume.data(), n);
        o.dataset(g.get(), "pressure", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, ps.pressure.data(), n);
        o.dataset(g.get(), "fluid", H5T_STD_I32LE, H5T_NATIVE_INT32, ps.fluid.data(), n);
        static_assert(sizeof(ParticleKind) == 1);
        o.dataset(g.get(), "kind", H5T_STD_U8LE, H5T_NATIVE_UINT8, ps.kind.data(), n);
        o.dataset(g.get(), "id", H5T_STD_I64LE, H5T_NATIVE_INT64, ps.id.data(), n);
        o.check(g.close(), "closing group 'particles'");
    }
    {
        Handle g = o.group(f.get(), "solver");
        o.attr(g.get(), "first_dt", s.first_dt);
        o.attr(g.get(), "min_dt_seen", s.min_dt_seen);
        o.attr(g.get(), "evaluations", s.evaluations);
        o.attr(g.get(), "wall_corrections", s.wall_corrections);
        o.attr(g.get(), "fallback_total", s.fallback_total);
        o.attr(g.get(), "rejected_steps", s.rejected_steps);
        o.attr(g.get(), "rebuilds_since_sort", s.rebuilds_since_sort);
        o.attr(g.get(), "neighbour_builds", s.neighbour_builds);
        o.dataset(g.get(), "rebuild_reference", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  coords<Dim>(s.rebuild_reference), s.rebuild_reference.size(), Dim);
        std::array<double, EnergyBudget::terms + 1> budget{};
        std::copy(s.energy.work.begin(), s.energy.work.end(), budget.begin());
        budget[EnergyBudget::terms] = s.energy.time_integration;
        o.dataset(g.get(), "energy_budget", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, budget.data(),
                  budget.size());
        if (s.carried) { // the PEC integrator's rates, which its next step starts from
            const CarriedRates<Dim>& r = *s.carried;
            Handle gc = o.group(g.get(), "carried_rates");
            o.dataset(gc.get(), "acceleration", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                      coords<Dim>(r.acceleration), r.acceleration.size(), Dim);
            o.dataset(gc.get(), "particle_velocity", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                      coords<Dim>(r.particle_velocity), r.particle_velocity.size(), Dim);
            o.dataset(gc.get(), "density_rate", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                      r.density_rate.data(), r.density_rate.size());
            o.dataset(gc.get(), "dissipation_rate", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT,
                      r.dissipation_rate.data(), r.dissipation_rate.size());
            o.check(gc.close(), "closing group 'solver/carried_rates'");
        }
        o.check(g.close(), "closing group 'solver'");
    }
    {
        Handle g = o.group(f.get(), "output");
        o.attr(g.get(), "next_frame", out.next_frame);
        o.attr(g.get(), "next_csv", out.next_csv);
        o.attr(g.get(), "last_frame_time", out.last_frame_time);
        o.attr(g.get(), "csv_rows", out.csv_rows);
        o.attr(g.get(), "csv_bytes", out.csv_bytes);
        o.attr(g.get(), "energy_start", out.energy_start);
        o.attr(g.get(), "energy_max", out.energy_max);
        o.attr(g.get(), "energy_scale", out.energy_scale);
        o.attr(g.get(), "min_wall_distance", out.min_wall_distance);
        o.dataset(g.get(), "frame_times", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, out.frame_times.data(),
                  out.frame_times.size());
        o.dataset(g.get(), "mass0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, out.mass0.data(),
                  out.mass0.size());
        o.dataset(g.get(), "volume0", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, out.volume0.data(),
                  out.volume0.size());
        o.check(g.close(), "closing group 'output'");
    }
    o.check(f.close(), "closing the file");
    o.check(fapl.close(), "closing the file access list");
}

void fsync_path(const fs::path& p, bool directory, const fs::path& shown) {
    const int fd = ::open(p.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0)
        throw std::runtime_error("checkpoint '" + shown.string() + "': cannot open '" + p.string() +
                                 "' to flush it: " + std::strerror(errno));
    const int r = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (r != 0)
        throw std::runtime_error("checkpoint '" + shown.string() + "': fsync of '" + p.string() +
                                 "' failed: " + std::strerror(err));
}

// ------------------------------------------------------------------------------------------
// Reading

class In {
public:
    explicit In(fs::path file) : file_(std::move(file)) {}

    [[noreturn]] void bad(const std::string& what) const {
        throw CheckpointError("checkpoint '" + file_.string() + "': " + what);
    }

    Handle open() const {
        std::error_code ec;
        if (!fs::exists(file_, ec))
            bad("no such file");
        if (fs::is_directory(file_, ec))
            bad("is a directory, not a checkpoint file");
        const htri_t is = H5Fis_hdf5(file_.c_str());
        if (is == 0) {
            H5Eclear2(H5E_DEFAULT);
            bad("not an HDF5 file (no HDF5 signature)");
        }
        if (is < 0)
            bad("cannot be read" + hdf5_detail());
        const hid_t f = H5Fopen(file_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f < 0)
            bad("cannot be opened as HDF5, the file is truncated or damaged" + hdf5_detail());
        return Handle(f, H5Fclose);
    }

    Handle object(hid_t file, const std::string& path, bool group) const {
        if (H5Lexists(file, path.c_str(), H5P_DEFAULT) <= 0 ||
            H5Oexists_by_name(file, path.c_str(), H5P_DEFAULT) <= 0) {
            H5Eclear2(H5E_DEFAULT);
            bad(std::string("missing ") + (group ? "group" : "dataset") + " '" + path + "'");
        }
        const hid_t id = group ? H5Gopen2(file, path.c_str(), H5P_DEFAULT)
                               : H5Dopen2(file, path.c_str(), H5P_DEFAULT);
        if (id < 0)
            bad("cannot open '" + path + "'" + hdf5_detail());
        return Handle(id, group ? H5Gclose : H5Dclose);
    }

    /// A scalar numeric attribute (converted to T) of the object named where.
    template <class T>
    T attr(hid_t obj, const std::string& where, const char* name) const {
        const std::string what = "attribute '" + std::string(name) + "' of '" + where + "'";
        const hid_t a = attribute(obj, what, name);
        Handle at(a, H5Aclose);
        Handle ty(H5Aget_type(a), H5Tclose);
        const H5T_class_t cls = H5Tget_class(ty.get());
        constexpr bool integer = std::is_integral_v<T>;
        if (integer ? cls != H5T_INTEGER : (cls != H5T_FLOAT && cls != H5T_INTEGER))
            bad(what + " is not " + (integer ? "an integer" : "a number"));
        Handle sp(H5Aget_space(a), H5Sclose);
        if (H5Sget_simple_extent_npoints(sp.get()) != 1)
            bad(what + " is not a single value");
        T v{};
        const hid_t mem = integer ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
        std::conditional_t<integer, std::int64_t, double> tmp{};
        if (H5Aread(a, mem, &tmp) < 0)
            bad("cannot read " + what + hdf5_detail());
        v = static_cast<T>(tmp);
        return v;
    }

    std::string string_attr(hid_t obj, const std::string& where, const char* name) const {
        const std::string what = "attribute '" + std::string(name) + "' of '" + where + "'";
        Handle at(attribute(obj, what, name), H5Aclose);
        Handle ty(H5Aget_type(at.get()), H5Tclose);
        if (H5Tget_class(ty.get()) != H5T_STRING)
            bad(what + " is not a string");
        Handle sp(H5Aget_space(at.get()), H5Sclose);
        if (H5Sget_simple_extent_npoints(sp.get()) != 1)
            bad(what + " is not a single string");
        if (H5Tis_variable_str(ty.get()) > 0) {
            Handle mem(vl_string_type(), H5Tclose);
            char* p = nullptr;
            if (H5Aread(at.get(), mem.get(), &p) < 0)
                bad("cannot read " + what + hdf5_detail());
            std::string r = p ? p : "";
            H5free_memory(p);
            return r;
        }
        const std::size_t size = H5Tget_size(ty.get());
        std::string buf(size, '\0');
        Handle mem(H5Tcopy(ty.get()), H5Tclose);
        if (H5Aread(at.get(), mem.get(), buf.data()) < 0)
            bad("cannot read " + what + hdf5_detail());
        return buf.substr(0, buf.find('\0'));
    }

    /// A string dataset: a scalar (one element) or a one-dimensional array.
    std::vector<std::string> strings(hid_t file, const std::string& path, bool scalar) const {
        Handle ds = object(file, path, false);
        Handle ty(H5Dget_type(ds.get()), H5Tclose);
        if (H5Tget_class(ty.get()) != H5T_STRING || H5Tis_variable_str(ty.get()) <= 0)
            bad("dataset '" + path + "' is not a variable-length string");
        Handle sp(H5Dget_space(ds.get()), H5Sclose);
        const int rank = H5Sget_simple_extent_ndims(sp.get());
        if (scalar ? rank != 0 : rank != 1)
            bad("dataset '" + path + "' is not " + (scalar ? "a single string" : "a list"));
        const hssize_t n = H5Sget_simple_extent_npoints(sp.get());
        std::vector<char*> p(static_cast<std::size_t>(std::max<hssize_t>(n, 0)), nullptr);
        std::vector<std::string> r;
        if (p.empty())
            return r;
        Handle mem(vl_string_type(), H5Tclose);
        if (H5Dread(ds.get(), mem.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) < 0)
            bad("cannot read dataset '" + path + "'" + hdf5_detail());
        for (char* s : p)
            r.emplace_back(s ? s : "");
        H5Dvlen_reclaim(mem.get(), sp.get(), H5P_DEFAULT, p.data());
        return r;
    }

    /// A numeric dataset of rows x cols (cols == 0: one-dimensional; rows < 0: any number).
    template <class T>
    std::vector<T> numbers(hid_t file, const std::string& path, hid_t mem_type, long long rows,
                           std::size_t cols, std::size_t* rows_read = nullptr) const {
        Handle ds = object(file, path, false);
        Handle ty(H5Dget_type(ds.get()), H5Tclose);
        const H5T_class_t cls = H5Tget_class(ty.get());
        if (std::is_floating_point_v<T> ? cls != H5T_FLOAT : cls != H5T_INTEGER)
            bad("dataset '" + path + "' is not of " +
                (std::is_floating_point_v<T> ? "floating-point" : "integer") + " type");
        Handle sp(H5Dget_space(ds.get()), H5Sclose);
        const int rank = H5Sget_simple_extent_ndims(sp.get());
        hsize_t dims[2] = {0, 0};
        if (rank != (cols == 0 ? 1 : 2) || H5Sget_simple_extent_dims(sp.get(), dims, nullptr) < 0)
            bad("dataset '" + path + "' has rank " + std::to_string(rank) + ", expected " +
                std::to_string(cols == 0 ? 1 : 2));
        if (cols != 0 && dims[1] != cols)
            bad("dataset '" + path + "' has " + std::to_string(dims[1]) + " columns, expected " +
                std::to_string(cols));
        if (rows >= 0 && dims[0] != static_cast<hsize_t>(rows))
            bad("dataset '" + path + "' has " + std::to_string(dims[0]) + " rows, expected " +
                std::to_string(rows));
        std::vector<T> v(static_cast<std::size_t>(dims[0]) * std::max<std::size_t>(cols, 1));
        if (!v.empty() && H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
            bad("cannot read dataset '" + path + "', the file is damaged" + hdf5_detail());
        if (rows_read)
            *rows_read = static_cast<std::size_t>(dims[0]);
        return v;
    }

private:
    hid_t attribute(hid_t obj, const std::string& what, const char* name) const {
        if (H5Aexists(obj, name) <= 0) {
            H5Eclear2(H5E_DEFAULT);
            bad("missing " + what);
        }
        const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
        if (a < 0)
            bad("cannot open " + what + hdf5_detail());
        return a;
    }

    fs::path file_;
};

CheckpointCase read_header(const In& in, hid_t f) {
    CheckpointCase h;
    if (H5Aexists(f, "format") <= 0 || in.string_attr(f, "/", "format") != format_name) {
        H5Eclear2(H5E_DEFAULT);
        in.bad("an HDF5 file but not an mlsph checkpoint (its root has no attribute "
               "format = \"" +
               std::string(format_name) + "\")");
    }
    h.format_version = in.attr<std::int64_t>(f, "/", "format_version");
    // version 2 differs from 3 only by the optional carried rates, which a midpoint run never has
    if (h.format_version != checkpoint_format_version && h.format_version != 2)
        in.bad("format version " + std::to_string(h.format_version) + "; this mlsph-run reads " +
               "versions 2 and " + std::to_string(checkpoint_format_version) + " only");
    const auto dim = in.attr<std::int64_t>(f, "/", "dimension");
    if (dim != 2 && dim != 3)
        in.bad("dimension " + std::to_string(dim) + " (2 or 3 expected)");
    h.dimension = static_cast<int>(dim);
    h.reason = in.string_attr(f, "/", "reason");
    h.time = in.attr<double>(f, "/", "time");
    h.step = in.attr<std::int64_t>(f, "/", "step");
    h.case_text = in.strings(f, "/case/text", true).at(0);
    h.case_source = in.strings(f, "/case/source", true).at(0);
    h.overrides = in.strings(f, "/case/overrides", false);
    if (h.case_text.empty())
        in.bad("dataset '/case/text' is empty (no case stored)");
    return h;
}

template <int Dim>
std::vector<Vec<Dim>> to_vecs(const std::vector<double>& flat) {
    std::vector<Vec<Dim>> v(flat.size() / Dim);
    for (std::size_t i = 0; i < v.size(); ++i)
        for (int k = 0; k < Dim; ++k)
            v[i][k] = flat[i * Dim + static_cast<std::size_t>(k)];
    return v;
}

} // namespace

template <int Dim>
void write_checkpoint(const fs::path& path, const CheckpointCase& header,
                      const SolverState<Dim>& solver, const OutputState& output) {
    {
        // The checkpoint names every ParticleSet field: a field added there must be added here.
        ParticleSet<Dim> probe;
        int fields = 0;
        probe.for_each_field([&fields](auto&) { ++fields; });
        if (fields != 9)
            throw std::logic_error("write_checkpoint: ParticleSet has " + std::to_string(fields) +
                                   " fields, the checkpoint writes 9");
    }
    const fs::path tmp = io_detail::temp_name(path);
    try {
        write_file<Dim>(tmp, path, header, solver, output);
        fsync_path(tmp, false, path);
    } catch (...) {
        std::error_code ignore;
        fs::remove(tmp, ignore);
        throw;
    }
    io_detail::commit_rename(tmp, path);
    const fs::path dir = path.parent_path().empty() ? fs::path(".") : path.parent_path();
    fsync_path(dir, true, path); // the rename itself must survive a power cut
}

CheckpointCase read_checkpoint_case(const fs::path& path) {
    QuietHdf5Errors quiet;
    const In in(path);
    Handle f = in.open();
    return read_header(in, f.get());
}

template <int Dim>
Checkpoint<Dim> read_checkpoint(const fs::path& path) {
    QuietHdf5Errors quiet;
    const In in(path);
    Handle f = in.open();
    Checkpoint<Dim> c;
    c.header = read_header(in, f.get());
    if (c.header.dimension != Dim)
        in.bad("a " + std::to_string(c.header.dimension) + "D checkpoint, the case is " +
               std::to_string(Dim) + "D");
    const hid_t fid = f.get();
    SolverState<Dim>& s = c.solver;
    s.time = c.header.time;
    s.steps = c.header.step;
    s.dt = in.attr<double>(fid, "/", "dt");

    auto& ps = s.particles;
    std::size_t n = 0;
    ps.position = to_vecs<Dim>(
        in.numbers<double>(fid, "/particles/position", H5T_NATIVE_DOUBLE, -1, Dim, &n));
    const auto rows = static_cast<long long>(n);
    ps.velocity =
        to_vecs<Dim>(in.numbers<double>(fid, "/particles/velocity", H5T_NATIVE_DOUBLE, rows, Dim));
    ps.density = in.numbers<double>(fid, "/particles/density", H5T_NATIVE_DOUBLE, rows, 0);
    ps.mass = in.numbers<double>(fid, "/particles/mass", H5T_NATIVE_DOUBLE, rows, 0);
    ps.volume = in.numbers<double>(fid, "/particles/volume", H5T_NATIVE_DOUBLE, rows, 0);
    ps.pressure = in.numbers<double>(fid, "/particles/pressure", H5T_NATIVE_DOUBLE, rows, 0);
    ps.fluid = in.numbers<std::int32_t>(fid, "/particles/fluid", H5T_NATIVE_INT32, rows, 0);
    const auto kind = in.numbers<std::uint8_t>(fid, "/particles/kind", H5T_NATIVE_UINT8, rows, 0);
    ps.id = in.numbers<std::int64_t>(fid, "/particles/id", H5T_NATIVE_INT64, rows, 0);
    ps.kind.resize(n);
    std::vector<char> seen(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        if (kind[i] > 1)
            in.bad("'/particles/kind' of particle " + std::to_string(i) + " is " +
                   std::to_string(kind[i]) + " (0 fluid or 1 wall expected)");
        ps.kind[i] = static_cast<ParticleKind>(kind[i]);
        const std::int64_t id = ps.id[i];
        if (id < 0 || id >= static_cast<std::int64_t>(n) || seen[static_cast<std::size_t>(id)])
            in.bad("'/particles/id' is not a permutation of 0.." + std::to_string(n - 1) + " (id " +
                   std::to_string(id) + " at row " + std::to_string(i) + ")");
        seen[static_cast<std::size_t>(id)] = 1;
        if (!ps.position[i].allFinite() || !ps.velocity[i].allFinite() ||
            !std::isfinite(ps.density[i]) || !std::isfinite(ps.mass[i]) ||
            !std::isfinite(ps.volume[i]) || !std::isfinite(ps.pressure[i]))
            in.bad("particle id " + std::to_string(id) + " (row " + std::to_string(i) +
                   ") has a non-finite value");
    }

    Handle g = in.object(fid, "/solver", true);
    s.first_dt = in.attr<double>(g.get(), "/solver", "first_dt");
    s.min_dt_seen = in.attr<double>(g.get(), "/solver", "min_dt_seen");
    s.evaluations = in.attr<std::int64_t>(g.get(), "/solver", "evaluations");
    s.wall_corrections = in.attr<std::int64_t>(g.get(), "/solver", "wall_corrections");
    s.fallback_total = in.attr<std::int64_t>(g.get(), "/solver", "fallback_total");
    s.rejected_steps = in.attr<std::int64_t>(g.get(), "/solver", "rejected_steps");
    s.rebuilds_since_sort = in.attr<std::int64_t>(g.get(), "/solver", "rebuilds_since_sort");
    s.neighbour_builds = in.attr<std::int64_t>(g.get(), "/solver", "neighbour_builds");
    s.rebuild_reference =
        to_vecs<Dim>(in.numbers<double>(fid, "/solver/rebuild_reference", H5T_NATIVE_DOUBLE,
                                        s.neighbour_builds > 0 ? rows : 0, Dim));
    for (const auto& x : s.rebuild_reference)
        if (!x.allFinite())
            in.bad("'/solver/rebuild_reference' has a non-finite position");
    const auto budget = in.numbers<double>(fid, "/solver/energy_budget", H5T_NATIVE_DOUBLE,
                                           EnergyBudget::terms + 1, 0);
    for (const double w : budget)
        if (!std::isfinite(w))
            in.bad("'/solver/energy_budget' has a non-finite value");
    std::copy(budget.begin(), budget.begin() + EnergyBudget::terms, s.energy.work.begin());
    s.energy.time_integration = budget[EnergyBudget::terms];
    if (H5Lexists(fid, "/solver/carried_rates", H5P_DEFAULT) > 0) {
        CarriedRates<Dim> r;
        const std::string at = "/solver/carried_rates/";
        r.acceleration = to_vecs<Dim>(
            in.numbers<double>(fid, at + "acceleration", H5T_NATIVE_DOUBLE, rows, Dim));
        r.particle_velocity = to_vecs<Dim>(
            in.numbers<double>(fid, at + "particle_velocity", H5T_NATIVE_DOUBLE, rows, Dim));
        r.density_rate = in.numbers<double>(fid, at + "density_rate", H5T_NATIVE_DOUBLE, rows, 0);
        r.dissipation_rate =
            in.numbers<float>(fid, at + "dissipation_rate", H5T_NATIVE_FLOAT, rows, 0);
        for (Index i = 0; i < static_cast<Index>(rows); ++i)
            if (!r.acceleration[i].allFinite() || !r.particle_velocity[i].allFinite() ||
                !std::isfinite(r.density_rate[i]) || !std::isfinite(r.dissipation_rate[i]))
                in.bad("'/solver/carried_rates' has a non-finite value at row " +
                       std::to_string(i));
        s.carried = std::move(r);
    }
    if (!std::isfinite(s.time) || !(s.dt >= 0.0) || !std::isfinite(s.dt) || s.steps < 0)
        in.bad("time " + io_detail::format_double(s.time) + ", dt " +
               io_detail::format_double(s.dt) + ", step " + std::to_string(s.steps) +
               " are not a valid clock");

    Handle go = in.object(fid, "/output", true);
    OutputState& o = c.output;
    o.next_frame = in.attr<double>(go.get(), "/output", "next_frame");
    o.next_csv = in.attr<double>(go.get(), "/output", "next_csv");
    o.last_frame_time = in.attr<double>(go.get(), "/output", "last_frame_time");
    o.csv_rows = in.attr<std::int64_t>(go.get(), "/output", "csv_rows");
    o.csv_bytes = in.attr<std::int64_t>(go.get(), "/output", "csv_bytes");
    o.energy_start = in.attr<double>(go.get(), "/output", "energy_start");
    o.energy_max = in.attr<double>(go.get(), "/output", "energy_max");
    o.energy_scale = in.attr<double>(go.get(), "/output", "energy_scale");
    o.min_wall_distance = in.attr<double>(go.get(), "/output", "min_wall_distance");
    o.frame_times = in.numbers<double>(fid, "/output/frame_times", H5T_NATIVE_DOUBLE, -1, 0);
    o.mass0 = in.numbers<double>(fid, "/output/mass0", H5T_NATIVE_DOUBLE, -1, 0);
    o.volume0 = in.numbers<double>(fid, "/output/volume0", H5T_NATIVE_DOUBLE,
                                   static_cast<long long>(o.mass0.size()), 0);
    if (o.csv_bytes < 0 || o.csv_rows < 0)
        in.bad("'/output' csv_rows / csv_bytes are negative");
    return c;
}

template void write_checkpoint<2>(const fs::path&, const CheckpointCase&, const SolverState<2>&,
                                  const OutputState&);
template void write_checkpoint<3>(const fs::path&, const CheckpointCase&, const SolverState<3>&,
                                  const OutputState&);
template Checkpoint<2> read_checkpoint<2>(const fs::path&);
template Checkpoint<3> read_checkpoint<3>(const fs::path&);

} // namespace mlsph
