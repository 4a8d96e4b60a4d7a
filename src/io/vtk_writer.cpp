// VTK XML PolyData frames (.vtp, appended raw data) and the ParaView collection (.pvd).
#include "mlsph/io/vtk_writer.hpp"

#include "io/io_detail.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mlsph {

namespace fs = std::filesystem;
using namespace io_detail;

namespace {

constexpr const char* byte_order =
    std::endian::native == std::endian::little ? "LittleEndian" : "BigEndian";

/// Collects the appended-data blocks (UInt64 byte count + raw bytes) and their offsets.
class Appended {
public:
    template <class T>
    std::size_t add(const T* data, std::size_t count) {
        const std::size_t offset = bytes_.size();
        const std::uint64_t nbytes = count * sizeof(T);
        append_raw(&nbytes, sizeof nbytes);
        if (count > 0)
            append_raw(data, nbytes);
        return offset;
    }
    const std::string& bytes() const { return bytes_; }

private:
    void append_raw(const void* p, std::size_t n) {
        const auto* c = static_cast<const char*>(p);
        bytes_.append(c, n);
    }
    std::string bytes_;
};

std::string vtp_document(const OutputFrame& fr) {
    const std::size_t n = fr.size();
    Appended app;
    std::ostringstream x;
    x << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"" << byte_order
      << "\" header_type=\"UInt64\">\n"
      << "  <PolyData>\n"
      << "    <FieldData>\n";
    {
        const double t = fr.time;
        const std::int64_t s = fr.step;
        x << "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
             "format=\"appended\" offset=\""
          << app.add(&t, 1) << "\"/>\n";
        x << "      <DataArray type=\"Int64\" Name=\"Step\" NumberOfTuples=\"1\" "
             "format=\"appended\" offset=\""
          << app.add(&s, 1) << "\"/>\n";
    }
    x << "    </FieldData>\n"
      << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
      << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
      << "      <PointData>\n";
    for (const auto& f : fr.fields) {
        const bool f64 = f.type == FieldType::Float64;
        const std::size_t off =
            f64 ? app.add(f.f64.data(), f.f64.size()) : app.add(f.i32.data(), f.i32.size());
        x << "        <DataArray type=\"" << (f64 ? "Float64" : "Int32") << "\" Name=\""
          << xml_escape(f.name) << "\" NumberOfComponents=\"" << f.components
          << "\" format=\"appended\" offset=\"" << off << "\"/>\n";
    }
    x << "      </PointData>\n"
      << "      <Points>\n"
      << "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" "
         "format=\"appended\" offset=\""
      << app.add(fr.points.empty() ? nullptr : fr.points.front().data(), 3 * n) << "\"/>\n"
      << "      </Points>\n";
    // One vertex cell per point so that ParaView draws (and counts) the points. Version 1.0
    // offsets: the end of each cell, n entries.
    std::vector<std::int64_t> conn(n), offs(n);
    for (std::size_t i = 0; i < n; ++i) {
        conn[i] = static_cast<std::int64_t>(i);
        offs[i] = static_cast<std::int64_t>(i + 1);
    }
    x << "      <Verts>\n"
      << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"appended\" offset=\""
      << app.add(conn.data(), n) << "\"/>\n"
      << "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"appended\" offset=\""
      << app.add(offs.data(), n) << "\"/>\n"
      << "      </Verts>\n"
      << "    </Piece>\n"
      << "  </PolyData>\n"
      << "  <AppendedData encoding=\"raw\">\n   _";
    std::string doc = x.str();
    doc += app.bytes();
    doc += "\n  </AppendedData>\n</VTKFile>\n";
    return doc;
}

std::string pvd_document(const std::vector<SeriesEntry>& frames) {
    std::ostringstream x;
    x << "<?xml version=\"1.0\"?>\n"
      << "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"" << byte_order << "\">\n"
      << "  <Collection>\n";
    for (const auto& [t, file] : frames)
        x << "    <DataSet timestep=\"" << format_double(t) << "\" group=\"\" part=\"0\" file=\""
          << xml_escape(file) << "\"/>\n";
    x << "  </Collection>\n</VTKFile>\n";
    return x.str();
}

std::string attribute(const std::string& element, const std::string& name, std::size_t from = 0) {
    const std::string key = " " + name + "=\"";
    const auto p = element.find(key, from);
    if (p == std::string::npos)
        return {};
    const auto b = p + key.size();
    const auto e = element.find('"', b);
    return e == std::string::npos ? std::string() : element.substr(b, e - b);
}

std::string xml_unescape(std::string s) {
    const std::pair<const char*, char> ents[] = {
        {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&amp;", '&'}};
    for (const auto& [ent, c] : ents)
        for (std::size_t p; (p = s.find(ent)) != std::string::npos;)
            s.replace(p, std::strlen(ent), 1, c);
    return s;
}

} // namespace

VtkSeriesWriter::VtkSeriesWriter(fs::path dir, std::string basename,
                                 std::vector<SeriesEntry> existing)
    : dir_(std::move(dir)), basename_(std::move(basename)), frames_(std::move(existing)) {
    check_basename(basename_, "VtkSeriesWriter");
    prepare_directory(dir_);
}

fs::path VtkSeriesWriter::write(const OutputFrame& frame) {
    frame.check_finite(); // before any file is touched
    const std::string file = frame_stem(basename_, frames_.size()) + ".vtp";
    const fs::path path = dir_ / file;
    write_atomically(path, vtp_document(frame));
    auto frames = frames_;
    frames.emplace_back(frame.time, file);
    write_atomically(collection_path(), pvd_document(frames));
    frames_ = std::move(frames);
    return path;
}

std::vector<SeriesEntry> VtkSeriesWriter::read_pvd(const fs::path& pvd) {
    std::ifstream in(pvd, std::ios::binary);
    if (!in)
        throw std::runtime_error("VtkSeriesWriter::read_pvd: cannot open '" + pvd.string() + "'");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    if (text.find("type=\"Collection\"") == std::string::npos)
        throw std::runtime_error("VtkSeriesWriter::read_pvd: '" + pvd.string() +
                                 "' is not a VTK collection");
    std::vector<SeriesEntry> r;
    for (std::size_t p = 0; (p = text.find("<DataSet ", p)) != std::string::npos;) {
        const auto e = text.find("/>", p);
        const std::string el = text.substr(p, e == std::string::npos ? e : e - p);
        const std::string t = attribute(el, "timestep"), f = attribute(el, "file");
        if (t.empty() || f.empty())
            throw std::runtime_error("VtkSeriesWriter::read_pvd: malformed DataSet in '" +
                                     pvd.string() + "'");
        r.emplace_back(parse_double(t, pvd.string()), xml_unescape(f));
        p += 9;
    }
    return r;
}

} // namespace mlsph
