// HDF5 frames (one file per frame) and their XDMF 3 temporal collection.
#include "mlsph/io/hdf5_writer.hpp"

#include "io/hdf5_detail.hpp"
#include "io/io_detail.hpp"

#include <hdf5.h>

#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace mlsph {

namespace fs = std::filesystem;
using namespace io_detail;

namespace {

herr_t collect_error(unsigned n, const H5E_error2_t* e, void* client) {
    auto* msg = static_cast<std::string*>(client);
    if (n < 3) { // the innermost few are enough
        *msg += n == 0 ? ": " : "; ";
        *msg += e->func_name ? e->func_name : "?";
        *msg += ": ";
        *msg += e->desc ? e->desc : "";
    }
    return 0;
}

[[noreturn]] void fail(const fs::path& file, const std::string& what) {
    std::string detail;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect_error, &detail);
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error("HDF5 output '" + file.string() + "': " + what + " failed" + detail);
}

/// Checks an herr_t / hid_t / htri_t result.
template <class T>
T check(T r, const fs::path& file, const std::string& what) {
    if (r < 0)
        fail(file, what);
    return r;
}

/// Owns one HDF5 identifier; close() reports failure, the destructor closes silently.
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
    void close(const fs::path& file, const std::string& what) {
        const hid_t id = id_;
        id_ = -1;
        check(close_(id), file, "closing " + what);
    }

private:
    hid_t id_;
    Closer close_;
};

void write_dataset(hid_t parent, const char* name, hid_t file_type, hid_t mem_type,
                   const void* data, std::size_t n, int comps, const fs::path& file) {
    const std::string what = std::string("dataset '") + name + "'";
    const hsize_t dims[2] = {static_cast<hsize_t>(n), static_cast<hsize_t>(comps)};
    Handle space(
        check(H5Screate_simple(comps == 1 ? 1 : 2, dims, nullptr), file, "dataspace of " + what),
        H5Sclose);
    Handle ds(check(H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT),
                    file, "creating " + what),
              H5Dclose);
    static const double dummy = 0.0;
    check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, n > 0 ? data : &dummy), file,
          "writing " + what);
    ds.close(file, what);
    space.close(file, "dataspace of " + what);
}

template <class T>
void write_attribute(hid_t obj, const char* name, hid_t file_type, hid_t mem_type, T value,
                     const fs::path& file) {
    const std::string what = std::string("attribute '") + name + "'";
    Handle space(check(H5Screate(H5S_SCALAR), file, "dataspace of " + what), H5Sclose);
    Handle at(check(H5Acreate2(obj, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), file,
                    "creating " + what),
              H5Aclose);
    check(H5Awrite(at.get(), mem_type, &value), file, "writing " + what);
    at.close(file, what);
    space.close(file, "dataspace of " + what);
}

/// Everything the XDMF description of one frame needs.
struct FieldDesc {
    std::string name;
    int components;
    FieldType type;
};
struct FrameDesc {
    double time;
    std::string file; ///< relative to the output directory
    std::size_t n;
    std::vector<FieldDesc> fields;
};

void write_h5(const fs::path& path, const OutputFrame& fr) {
    QuietHdf5Errors quiet;
    const std::size_t n = fr.size();
    Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), path, "H5Pcreate"), H5Pclose);
    // STRONG: H5Fclose really closes the file even if an identifier leaked.
    check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), path, "H5Pset_fclose_degree");
    Handle f(check(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), path,
                   "creating the file"),
             H5Fclose);
    write_attribute(f.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, fr.time, path);
    write_attribute(f.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, fr.step, path);
    write_dataset(f.get(), "points", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                  fr.points.empty() ? nullptr : fr.points.front().data(), n, 3, path);
    std::vector<std::int64_t> conn(n);
    std::iota(conn.begin(), conn.end(), std::int64_t{0});
    write_dataset(f.get(), "connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, conn.data(), n, 1,
                  path);
    // Track creation order so that a restart re-reads the fields in the order written.
    Handle gcpl(check(H5Pcreate(H5P_GROUP_CREATE), path, "H5Pcreate"), H5Pclose);
    check(H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
          path, "H5Pset_link_creation_order");
    Handle g(check(H5Gcreate2(f.get(), "fields", H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), path,
                   "creating group '/fields'"),
             H5Gclose);
    gcpl.close(path, "the group creation list");
    for (const auto& fd : fr.fields) {
        if (fd.type == FieldType::Float64)
            write_dataset(g.get(), fd.name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                          fd.f64.data(), n, fd.components, path);
        else
            write_dataset(g.get(), fd.name.c_str(), H5T_STD_I32LE, H5T_NATIVE_INT32, fd.i32.data(),
                          n, fd.components, path);
    }
    g.close(path, "group '/fields'");
    f.close(path, "the file");
    fapl.close(path, "the file access list");
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* client) {
    static_cast<std::vector<std::string>*>(client)->emplace_back(name);
    return 0;
}

/// Re-reads the layout of an existing frame file (for a restarted series).
FrameDesc describe_h5(const fs::path& dir, const SeriesEntry& e) {
    QuietHdf5Errors quiet;
    const fs::path path = dir / e.second;
    FrameDesc d{e.first, e.second, 0, {}};
    Handle f(check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path, "opening the file"),
             H5Fclose);
    {
        Handle ds(check(H5Dopen2(f.get(), "points", H5P_DEFAULT), path, "opening '/points'"),
                  H5Dclose);
        Handle sp(check(H5Dget_space(ds.get()), path, "dataspace of '/points'"), H5Sclose);
        hsize_t dims[2] = {0, 0};
        if (check(H5Sget_simple_extent_dims(sp.get(), dims, nullptr), path, "dims of '/points'") !=
                2 ||
            dims[1] != 3)
            throw std::runtime_error("HDF5 output '" + path.string() + "': '/points' is not n x 3");
        d.n = static_cast<std::size_t>(dims[0]);
    }
    Handle g(check(H5Gopen2(f.get(), "fields", H5P_DEFAULT), path, "opening '/fields'"), H5Gclose);
    std::vector<std::string> names;
    check(H5Literate(g.get(), H5_INDEX_CRT_ORDER, H5_ITER_INC, nullptr, collect_name, &names), path,
          "listing '/fields'");
    for (const auto& name : names) {
        const std::string what = "'/fields/" + name + "'";
        Handle ds(check(H5Dopen2(g.get(), name.c_str(), H5P_DEFAULT), path, "opening " + what),
                  H5Dclose);
        Handle sp(check(H5Dget_space(ds.get()), path, "dataspace of " + what), H5Sclose);
        Handle ty(check(H5Dget_type(ds.get()), path, "type of " + what), H5Tclose);
        hsize_t dims[2] = {0, 0};
        const int rank =
            check(H5Sget_simple_extent_dims(sp.get(), dims, nullptr), path, "dims of " + what);
        const H5T_class_t cls = H5Tget_class(ty.get());
        FieldDesc fd{name, rank == 2 ? static_cast<int>(dims[1]) : 1,
                     cls == H5T_INTEGER ? FieldType::Int32 : FieldType::Float64};
        if (dims[0] != d.n || (rank == 2 && fd.components != 3) || rank > 2 ||
            (cls != H5T_INTEGER && cls != H5T_FLOAT))
            throw std::runtime_error("HDF5 output '" + path.string() + "': unexpected layout of " +
                                     what);
        d.fields.push_back(fd);
    }
    return d;
}

FrameDesc describe_frame(const OutputFrame& fr, const std::string& file) {
    FrameDesc d{fr.time, file, fr.size(), {}};
    for (const auto& f : fr.fields)
        d.fields.push_back({f.name, f.components, f.type});
    return d;
}

std::string data_item(const FrameDesc& d, const std::string& h5path, int comps, bool integer,
                      int precision) {
    std::ostringstream x;
    x << "<DataItem Dimensions=\"" << d.n;
    if (comps > 1)
        x << " " << comps;
    x << "\" NumberType=\"" << (integer ? "Int" : "Float") << "\" Precision=\"" << precision
      << "\" Format=\"HDF\">" << xml_escape(d.file) << ":" << h5path << "</DataItem>";
    return x.str();
}

/// One <Grid> of the temporal collection. ParaView 5.11's Xdmf3 readers need: an explicit
/// connectivity DataItem for Polyvertex (else zero cells), NumberOfElements on the Topology,
/// and GeometryType XYZ (X_Y_Z reads as zero points).
std::string grid_xml(const FrameDesc& d) {
    std::ostringstream x;
    const std::string stem = fs::path(d.file).stem().string();
    x << "      <Grid Name=\"" << xml_escape(stem) << "\" GridType=\"Uniform\">\n"
      << "        <Time Value=\"" << format_double(d.time) << "\"/>\n"
      << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << d.n
      << "\" NodesPerElement=\"1\">\n"
      << "          " << data_item(d, "/connectivity", 1, true, 8) << "\n"
      << "        </Topology>\n"
      << "        <Geometry GeometryType=\"XYZ\">\n"
      << "          " << data_item(d, "/points", 3, false, 8) << "\n"
      << "        </Geometry>\n";
    for (const auto& f : d.fields) {
        const bool integer = f.type == FieldType::Int32;
        x << "        <Attribute Name=\"" << xml_escape(f.name) << "\" AttributeType=\""
          << (f.components == 3 ? "Vector" : "Scalar") << "\" Center=\"Node\">\n"
          << "          "
          << data_item(d, "/fields/" + f.name, f.components, integer, integer ? 4 : 8) << "\n"
          << "        </Attribute>\n";
    }
    x << "      </Grid>\n";
    return x.str();
}

std::string xdmf_document(const std::string& basename, const std::vector<std::string>& grids) {
    std::ostringstream x;
    x << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
      << "  <Domain>\n"
      << "    <Grid Name=\"" << xml_escape(basename)
      << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& g : grids)
        x << g;
    x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    return x.str();
}

} // namespace

Hdf5SeriesWriter::Hdf5SeriesWriter(fs::path dir, std::string basename,
                                   std::vector<SeriesEntry> existing)
    : dir_(std::move(dir)), basename_(std::move(basename)), frames_(std::move(existing)) {
    check_basename(basename_, "Hdf5SeriesWriter");
    prepare_directory(dir_);
    for (const auto& e : frames_)
        grids_.push_back(grid_xml(describe_h5(dir_, e)));
}

fs::path Hdf5SeriesWriter::write(const OutputFrame& frame) {
    frame.check_finite(); // before any file is touched
    const std::string file = frame_stem(basename_, frames_.size()) + ".h5";
    const fs::path path = dir_ / file;
    const fs::path tmp = temp_name(path);
    try {
        write_h5(tmp, frame); // fully closed on return
    } catch (...) {
        std::error_code ignore;
        fs::remove(tmp, ignore);
        throw;
    }
    commit_rename(tmp, path);
    auto grids = grids_;
    grids.push_back(grid_xml(describe_frame(frame, file)));
    write_atomically(collection_path(), xdmf_document(basename_, grids));
    grids_ = std::move(grids);
    frames_.emplace_back(frame.time, file);
    return path;
}

std::vector<SeriesEntry> Hdf5SeriesWriter::read_xdmf(const fs::path& xdmf) {
    std::ifstream in(xdmf, std::ios::binary);
    if (!in)
        throw std::runtime_error("Hdf5SeriesWriter::read_xdmf: cannot open '" + xdmf.string() +
                                 "'");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    if (text.find("CollectionType=\"Temporal\"") == std::string::npos)
        throw std::runtime_error("Hdf5SeriesWriter::read_xdmf: '" + xdmf.string() +
                                 "' is not a temporal collection");
    std::vector<SeriesEntry> r;
    const std::string tkey = "<Time Value=\"", dkey = "Format=\"HDF\">";
    for (std::size_t p = 0; (p = text.find(tkey, p)) != std::string::npos;) {
        p += tkey.size();
        const auto te = text.find('"', p);
        const auto d = text.find(dkey, te);
        const auto de = d == std::string::npos ? d : text.find(':', d);
        if (te == std::string::npos || de == std::string::npos)
            throw std::runtime_error("Hdf5SeriesWriter::read_xdmf: malformed grid in '" +
                                     xdmf.string() + "'");
        r.emplace_back(parse_double(std::string_view(text).substr(p, te - p), xdmf.string()),
                       text.substr(d + dkey.size(), de - d - dkey.size()));
    }
    return r;
}

} // namespace mlsph
