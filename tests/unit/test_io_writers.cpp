// The output layer without an HDF5 reader: make_frame, the finiteness check, the VTK XML series
// (.vtp decoded back and compared exactly, .pvd parsed), atomic replacement, resume, and the CSV
// time series, the one name rule and the JSON strings of the summary. HDF5 read-back is in
// tests/io/test_io_hdf5.cpp.
#include "io/io_detail.hpp"
#include "mlsph/io/csv_writer.hpp"
#include "mlsph/io/hdf5_writer.hpp"
#include "mlsph/io/names.hpp"
#include "mlsph/io/output_frame.hpp"
#include "mlsph/io/vtk_writer.hpp"
#include "support/io_fixtures.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

using namespace mlsph;
namespace fs = std::filesystem;

namespace {

using test::all_fields;
using test::count;
using test::slurp;

fs::path fresh_dir(const std::string& name) {
    return test::fresh_dir("io_writers", name);
}

template <int Dim>
ParticleSet<Dim> sample(int n, int frame) {
    auto ps = test::sample_particles<Dim>(
        n, frame, [&](int i, int d) { return 0.1 * i + 0.01 * d + 1.0 / 3.0 + frame; },
        [&](int i, int d) { return -0.5 * i + d + frame / 7.0; });
    for (int i = 0; i < n; ++i)
        ps.id[i] = 1000 + i;
    return ps;
}

/// Minimal reader of our .vtp: returns the raw bytes of the appended array called `name`
/// (inside <Points> the array is "Points"), after checking the UInt64 block header.
std::string vtp_array(const std::string& doc, const std::string& name) {
    const auto a = doc.find("Name=\"" + name + "\"");
    EXPECT_NE(a, std::string::npos) << name;
    if (a == std::string::npos)
        return {};
    const auto o = doc.find("offset=\"", a) + 8;
    const std::size_t offset = std::stoull(doc.substr(o, doc.find('"', o) - o));
    const auto data = doc.find("<AppendedData encoding=\"raw\">");
    EXPECT_NE(data, std::string::npos);
    const auto base = doc.find('_', data) + 1;
    std::uint64_t nbytes = 0;
    std::memcpy(&nbytes, doc.data() + base + offset, sizeof nbytes);
    return doc.substr(base + offset + sizeof nbytes, nbytes);
}

template <class T>
std::vector<T> as(const std::string& bytes) {
    std::vector<T> v(bytes.size() / sizeof(T));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
    return v;
}

void expect_vtp_matches(const fs::path& path, const OutputFrame& fr) {
    const std::string doc = slurp(path);
    const std::size_t n = fr.size();
    EXPECT_NE(doc.find("type=\"PolyData\""), std::string::npos);
    EXPECT_NE(doc.find("header_type=\"UInt64\""), std::string::npos);
    EXPECT_NE(doc.find("byte_order=\"LittleEndian\""), std::string::npos);
    EXPECT_NE(doc.find("NumberOfPoints=\"" + std::to_string(n) + "\" NumberOfVerts=\"" +
                       std::to_string(n) + "\""),
              std::string::npos);
    EXPECT_EQ(doc.substr(doc.size() - 11), "</VTKFile>\n");
    const auto pts = as<double>(vtp_array(doc, "Points"));
    ASSERT_EQ(pts.size(), 3 * n);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_EQ(pts[3 * i + c], fr.points[i][c]);
    const auto conn = as<std::int64_t>(vtp_array(doc, "connectivity"));
    const auto offs = as<std::int64_t>(vtp_array(doc, "offsets"));
    ASSERT_EQ(conn.size(), n);
    ASSERT_EQ(offs.size(), n);
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(conn[i], static_cast<std::int64_t>(i));
        EXPECT_EQ(offs[i], static_cast<std::int64_t>(i + 1));
    }
    EXPECT_EQ(as<double>(vtp_array(doc, "TimeValue")), std::vector<double>{fr.time});
    for (const auto& f : fr.fields) {
        const std::string el = "<DataArray type=\"" +
                               std::string(f.type == FieldType::Float64 ? "Float64" : "Int32") +
                               "\" Name=\"" + f.name + "\" NumberOfComponents=\"" +
                               std::to_string(f.components) + "\"";
        EXPECT_NE(doc.find(el), std::string::npos) << el;
        if (f.type == FieldType::Float64)
            EXPECT_EQ(as<double>(vtp_array(doc, f.name)), f.f64) << f.name;
        else
            EXPECT_EQ(as<std::int32_t>(vtp_array(doc, f.name)), f.i32) << f.name;
    }
}

template <int Dim>
void vtk_series(const std::string& name) {
    const fs::path dir = fresh_dir(name) / "nested" / "dir"; // created by the writer
    VtkSeriesWriter w(dir, name);
    std::vector<OutputFrame> written;
    for (int f = 0; f < 3; ++f) {
        auto fr =
            make_frame(sample<Dim>(30 + f, f), 0.1 * f + 1.0 / 3.0, 10 * f, all_fields, f != 1);
        std::vector<std::array<double, 3>> g(fr.size(), {1.5, -2.5, 0.1 * f});
        fr.add_vector("grad_invariants", g);
        const auto path = w.write(fr);
        EXPECT_EQ(path, dir / (name + "_00000" + std::to_string(f) + ".vtp"));
        written.push_back(fr);
        EXPECT_EQ(w.frames().size(), static_cast<std::size_t>(f + 1));
    }
    const std::string pvd = slurp(dir / (name + ".pvd"));
    EXPECT_NE(pvd.find("type=\"Collection\""), std::string::npos);
    EXPECT_EQ(count(pvd, "<DataSet "), 3u);
    const auto listed = VtkSeriesWriter::read_pvd(dir / (name + ".pvd"));
    ASSERT_EQ(listed.size(), 3u);
    for (std::size_t f = 0; f < 3; ++f) {
        EXPECT_EQ(listed[f].first, written[f].time); // exact: shortest round-trip form
        EXPECT_EQ(listed[f].second, name + "_00000" + std::to_string(f) + ".vtp");
        EXPECT_TRUE(fs::exists(dir / listed[f].second));
        expect_vtp_matches(dir / listed[f].second, written[f]);
    }
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_NE(e.path().extension(), ".tmp") << "leftover " << e.path();
}

} // namespace

// ---- OutputFrame / make_frame ----

TEST(IoFrame, MakeFrame2DPadsAndFiltersWalls) {
    const auto ps = sample<2>(8, 0);
    const auto all = make_frame(ps, 1.5, 7, all_fields, true);
    EXPECT_EQ(all.time, 1.5);
    EXPECT_EQ(all.step, 7);
    ASSERT_EQ(all.size(), 8u);
    ASSERT_EQ(all.fields.size(), all_fields.size());
    for (std::size_t i = 0; i < 8; ++i) {
        EXPECT_EQ(all.points[i][0], ps.position[i][0]);
        EXPECT_EQ(all.points[i][1], ps.position[i][1]);
        EXPECT_EQ(all.points[i][2], 0.0);
    }
    const auto* v = all.find("velocity");
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(v->components, 3);
    EXPECT_EQ(v->f64[3 * 5 + 1], ps.velocity[5][1]);
    EXPECT_EQ(v->f64[3 * 5 + 2], 0.0);
    const auto* id = all.find("id");
    ASSERT_NE(id, nullptr);
    EXPECT_EQ(id->type, FieldType::Int32);
    EXPECT_EQ(id->i32[4], 1004);
    EXPECT_EQ(all.find("kind")->i32[4], 1); // wall
    EXPECT_EQ(all.find("pressure")->f64[6], ps.pressure[6]);

    const auto fluid = make_frame(ps, 1.5, 7, {"id", "kind", "position"}, false);
    ASSERT_EQ(fluid.size(), 6u); // particles 0 and 4 are walls
    EXPECT_EQ(fluid.fields.size(), 2u);
    EXPECT_EQ(fluid.find("id")->i32,
              (std::vector<std::int32_t>{1001, 1002, 1003, 1005, 1006, 1007}));
    for (auto k : fluid.find("kind")->i32)
        EXPECT_EQ(k, 0);
}

TEST(IoFrame, MakeFrame3DKeepsZ) {
    const auto ps = sample<3>(4, 2);
    const auto fr = make_frame(ps, 0.0, 0, {"velocity"}, true);
    EXPECT_EQ(fr.points[3][2], ps.position[3][2]);
    EXPECT_EQ(fr.find("velocity")->f64[3 * 3 + 2], ps.velocity[3][2]);
}

TEST(IoFrame, UnknownFieldIsNamed) {
    const auto ps = sample<2>(3, 0);
    try {
        make_frame(ps, 0.0, 0, {"density", "vorticityy"}, true);
        FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("vorticityy"), std::string::npos) << e.what();
    }
}

TEST(IoFrame, IdOutOfInt32RangeThrows) {
    auto ps = sample<2>(3, 0);
    ps.id[1] = std::int64_t{1} << 40;
    EXPECT_THROW(make_frame(ps, 0.0, 0, {"id"}, true), std::out_of_range);
}

TEST(IoFrame, AddFieldValidates) {
    OutputFrame fr;
    fr.points.assign(3, {0.0, 0.0, 0.0});
    const std::vector<double> three = {1, 2, 3}, two = {1, 2};
    fr.add_scalar("mls_fallback_fraction", three);
    EXPECT_THROW(fr.add_scalar("mls_fallback_fraction", three), std::invalid_argument);
    EXPECT_THROW(fr.add_scalar("short", two), std::invalid_argument);
    EXPECT_THROW(fr.add_scalar("points", three), std::invalid_argument);
    EXPECT_THROW(fr.add_scalar("bad/name", three), std::invalid_argument);
    EXPECT_THROW(fr.add_scalar("", three), std::invalid_argument);
    fr.add_int("mls_fallback", std::vector<std::int32_t>{0, 1, 0});
    fr.add_vector<2>("grad", std::vector<Vec2d>{{1, 2}, {3, 4}, {5, 6}});
    ASSERT_NE(fr.find("grad"), nullptr);
    EXPECT_EQ(fr.find("grad")->f64, (std::vector<double>{1, 2, 0, 3, 4, 0, 5, 6, 0}));
    EXPECT_NO_THROW(fr.check_finite());
    fr.fields[0].f64.pop_back(); // corrupted by hand
    EXPECT_THROW(fr.check_finite(), std::invalid_argument);
}

TEST(IoFrame, CheckFiniteNamesFieldParticleAndTime) {
    auto ps = sample<3>(6, 0);
    ps.velocity[4][1] = std::nan("");
    const auto fr = make_frame(ps, 2.75, 3, {"pressure", "velocity"}, true);
    try {
        fr.check_finite();
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'velocity'"), std::string::npos) << m;
        EXPECT_NE(m.find("particle 4"), std::string::npos) << m;
        EXPECT_NE(m.find("component 1"), std::string::npos) << m;
        EXPECT_NE(m.find("time 2.75"), std::string::npos) << m;
    }
    auto ps2 = sample<2>(6, 0);
    ps2.position[2][0] = -std::numeric_limits<double>::infinity();
    const auto fr2 = make_frame(ps2, 1.0, 3, {}, true);
    try {
        fr2.check_finite();
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("points"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("particle 2"), std::string::npos) << e.what();
    }
}

// ---- VTK series ----

TEST(IoVtk, Series2D) {
    vtk_series<2>("vtk2d");
}
TEST(IoVtk, Series3D) {
    vtk_series<3>("vtk3d");
}

TEST(IoVtk, NonFiniteFrameWritesNoFileAndKeepsThePvd) {
    const fs::path dir = fresh_dir("vtk_nan");
    VtkSeriesWriter w(dir, "s");
    w.write(make_frame(sample<2>(5, 0), 0.0, 0, {"pressure"}, true));
    const std::string pvd_before = slurp(dir / "s.pvd");
    auto ps = sample<2>(5, 1);
    ps.pressure[2] = std::nan("");
    EXPECT_THROW(w.write(make_frame(ps, 0.5, 1, {"pressure"}, true)), std::runtime_error);
    EXPECT_FALSE(fs::exists(dir / "s_000001.vtp"));
    EXPECT_EQ(slurp(dir / "s.pvd"), pvd_before);
    EXPECT_EQ(w.frames().size(), 1u);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir))
        ++files;
    EXPECT_EQ(files, 2u); // s_000000.vtp and s.pvd, no temporary

    // Nothing at all for a fresh series.
    const fs::path dir2 = fresh_dir("vtk_nan_first");
    VtkSeriesWriter w2(dir2, "s");
    EXPECT_THROW(w2.write(make_frame(ps, 0.5, 1, {"pressure"}, true)), std::runtime_error);
    EXPECT_TRUE(fs::is_empty(dir2));
    const fs::path dir3 = fresh_dir("h5_nan_first");
    Hdf5SeriesWriter w3(dir3, "s");
    EXPECT_THROW(w3.write(make_frame(ps, 0.5, 1, {"pressure"}, true)), std::runtime_error);
    EXPECT_TRUE(fs::is_empty(dir3));
}

TEST(IoVtk, ResumeContinuesTheSeries) {
    const fs::path dir = fresh_dir("vtk_resume");
    {
        VtkSeriesWriter w(dir, "r");
        w.write(make_frame(sample<3>(4, 0), 0.0, 0, {"density"}, true));
        w.write(make_frame(sample<3>(4, 1), 0.1, 1, {"density"}, true));
    }
    const auto existing = VtkSeriesWriter::read_pvd(dir / "r.pvd");
    ASSERT_EQ(existing.size(), 2u);
    VtkSeriesWriter w(dir, "r", existing);
    EXPECT_EQ(w.write(make_frame(sample<3>(4, 2), 0.2, 2, {"density"}, true)),
              dir / "r_000002.vtp");
    const auto all = VtkSeriesWriter::read_pvd(dir / "r.pvd");
    ASSERT_EQ(all.size(), 3u);
    EXPECT_EQ(all[0].second, "r_000000.vtp");
    EXPECT_EQ(all[1].first, 0.1);
    EXPECT_EQ(all[2].second, "r_000002.vtp");
}

TEST(IoVtk, UncreatableDirectoryNamesThePath) {
    const fs::path dir = fresh_dir("vtk_blocked");
    fs::create_directories(dir);
    std::ofstream(dir / "plain_file") << "x";
    const fs::path bad = dir / "plain_file" / "out";
    try {
        VtkSeriesWriter w(bad, "s");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
    EXPECT_THROW(VtkSeriesWriter(dir, "bad name"), std::invalid_argument);
}

// ---- CSV ----

TEST(IoCsv, HeaderAndExactRows) {
    const fs::path path = fresh_dir("csv") / "sub" / "energy.csv";
    const std::vector<std::vector<double>> rows = {
        {0.0, 1.0 / 3.0, -2.5e-300, 12345678901234567.0},
        {0.1, std::nextafter(1.0, 2.0), 6.02214076e23, -0.0},
        {0.2, 5e-324, 1e308, 42.0}};
    {
        CsvTimeSeries csv(path, {"time", "kinetic", "potential", "total"});
        for (const auto& r : rows) {
            csv.append(r);
            // Flushed after every row: the file already holds it while the writer is open.
            const std::string now = slurp(path);
            EXPECT_EQ(now.back(), '\n');
        }
        EXPECT_THROW(csv.append({1.0, 2.0}), std::invalid_argument);
        EXPECT_THROW(csv.append({1.0, 2.0, std::nan(""), 4.0}), std::runtime_error);
    }
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "time,kinetic,potential,total");
    std::size_t k = 0;
    while (std::getline(in, line)) {
        ASSERT_LT(k, rows.size());
        std::stringstream ss(line);
        std::string cell;
        std::vector<double> got;
        while (std::getline(ss, cell, ','))
            got.push_back(std::strtod(cell.c_str(), nullptr));
        ASSERT_EQ(got.size(), rows[k].size()) << line;
        for (std::size_t c = 0; c < got.size(); ++c) {
            EXPECT_EQ(got[c], rows[k][c]) << line;
            EXPECT_EQ(std::signbit(got[c]), std::signbit(rows[k][c])) << line;
        }
        ++k;
    }
    EXPECT_EQ(k, rows.size());
}

TEST(IoCsv, AppendModeKeepsRowsAndChecksHeader) {
    const fs::path path = fresh_dir("csv_append") / "probe.csv";
    {
        CsvTimeSeries csv(path, {"t", "p"});
        csv.append({0.0, 1.0});
    }
    {
        CsvTimeSeries csv(path, {"t", "p"}, CsvTimeSeries::Mode::Append);
        csv.append({0.5, 2.0});
    }
    EXPECT_EQ(slurp(path), "t,p\n0,1\n0.5,2\n");
    EXPECT_THROW(CsvTimeSeries(path, {"t", "q"}, CsvTimeSeries::Mode::Append), std::runtime_error);
    EXPECT_EQ(slurp(path), "t,p\n0,1\n0.5,2\n");
    CsvTimeSeries fresh(path, {"t", "p"});
    EXPECT_EQ(slurp(path), "t,p\n");
    EXPECT_THROW(CsvTimeSeries(path, {"a,b"}), std::invalid_argument);
}

// One rule for every name that reaches a file or column name (the case reader checks the same).
TEST(IoNames, OneRuleForFilesColumnsAndFields) {
    for (const char* ok : {"A", "water", "tank-1.5_b", "..", "0"})
        EXPECT_TRUE(valid_name(ok)) << ok;
    for (const char* bad : {"", "tank \"A\"", "wa\"ter", "a,b", "a b", "a/b", "a\\b", "p\t", "\xC2\xA7",
                            "a<b", "a&b"})
        EXPECT_FALSE(valid_name(bad)) << bad;
    const fs::path dir = fresh_dir("names");
    EXPECT_THROW(CsvTimeSeries(dir / "c.csv", {"time", "p_gauge 1"}), std::invalid_argument);
    EXPECT_THROW(VtkSeriesWriter(dir, "tank\"A\""), std::invalid_argument);
    EXPECT_THROW(Hdf5SeriesWriter(dir, "a/b"), std::invalid_argument);
}

TEST(IoJson, StringsAreEscaped) {
    using io_detail::json_string;
    EXPECT_EQ(json_string(""), "\"\"");
    EXPECT_EQ(json_string("plain"), "\"plain\"");
    EXPECT_EQ(json_string("say \"hi\""), "\"say \\\"hi\\\"\"");
    EXPECT_EQ(json_string("C:\\out\\"), "\"C:\\\\out\\\\\"");
    EXPECT_EQ(json_string("a\nb\tc\rd\be\ff"), "\"a\\nb\\tc\\rd\\be\\ff\"");
    EXPECT_EQ(json_string(std::string("\x01\x1f\x7f", 3)), "\"\\u0001\\u001f\\u007f\"");
    EXPECT_EQ(json_string(std::string("nul\0", 4)), "\"nul\\u0000\"");
    // Valid UTF-8 as it is; a byte outside valid UTF-8 as U+FFFD (any path gives valid JSON).
    EXPECT_EQ(json_string("caf\xC3\xA9 \xF0\x9F\x8C\x8A"), "\"caf\xC3\xA9 \xF0\x9F\x8C\x8A\"");
    EXPECT_EQ(json_string("a\xFF" "b"), "\"a\\ufffdb\"");
    EXPECT_EQ(json_string("\xC3"), "\"\\ufffd\"");           // cut short
    EXPECT_EQ(json_string("\xC0\xAF"), "\"\\ufffd\\ufffd\"");  // overlong '/'
    EXPECT_EQ(json_string("\xED\xA0\x80"), "\"\\ufffd\\ufffd\\ufffd\""); // a surrogate
}
