// Reads the .h5 frames written by Hdf5SeriesWriter back with the HDF5 C API and compares every
// value exactly with what was written (2D and 3D, 3 frames each); also checks the .xdmf
// collection and continuing a series (restart).
#include "mlsph/io/hdf5_writer.hpp"
#include "mlsph/io/output_frame.hpp"
#include "support/io_fixtures.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

using namespace mlsph;
namespace fs = std::filesystem;

namespace {

using test::all_fields;
using test::count;
using test::slurp;

fs::path fresh_dir(const std::string& name) {
    return test::fresh_dir("io_hdf5", name);
}

template <int Dim>
ParticleSet<Dim> sample(int n, int frame) {
    // Positions that are not short decimals.
    return test::sample_particles<Dim>(
        n, frame, [&](int i, int d) { return 0.1 * i + 0.01 * d + 1e-17 * frame + 1.0 / 3.0; },
        [&](int i, int d) { return -0.5 * i + d + frame * 0.1; });
}

/// Reads a whole dataset; checks its rank/dims and stored type class.
template <class T>
std::vector<T> read_dataset(hid_t file, const char* path, hid_t mem_type, H5T_class_t cls,
                            std::vector<hsize_t> expect_dims) {
    hid_t ds = H5Dopen2(file, path, H5P_DEFAULT);
    EXPECT_GE(ds, 0) << path;
    if (ds < 0)
        return {};
    hid_t sp = H5Dget_space(ds);
    hsize_t dims[2] = {0, 0};
    const int rank = H5Sget_simple_extent_dims(sp, dims, nullptr);
    EXPECT_EQ(rank, static_cast<int>(expect_dims.size())) << path;
    for (int r = 0; r < rank && r < static_cast<int>(expect_dims.size()); ++r)
        EXPECT_EQ(dims[r], expect_dims[static_cast<std::size_t>(r)]) << path;
    hid_t ty = H5Dget_type(ds);
    EXPECT_EQ(H5Tget_class(ty), cls) << path;
    std::size_t n = 1;
    for (auto d : expect_dims)
        n *= d;
    std::vector<T> v(n);
    EXPECT_GE(H5Dread(ds, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << path;
    H5Tclose(ty);
    H5Sclose(sp);
    H5Dclose(ds);
    return v;
}

template <class T>
T read_attribute(hid_t file, const char* name, hid_t mem_type) {
    T v{};
    hid_t a = H5Aopen(file, name, H5P_DEFAULT);
    EXPECT_GE(a, 0) << name;
    EXPECT_GE(H5Aread(a, mem_type, &v), 0) << name;
    H5Aclose(a);
    return v;
}

void expect_file_matches(const fs::path& path, const OutputFrame& fr) {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0) << path;
    const hsize_t n = fr.size();
    EXPECT_EQ(read_attribute<double>(f, "time", H5T_NATIVE_DOUBLE), fr.time);
    EXPECT_EQ(read_attribute<std::int64_t>(f, "step", H5T_NATIVE_INT64), fr.step);
    const auto pts = read_dataset<double>(f, "/points", H5T_NATIVE_DOUBLE, H5T_FLOAT, {n, 3});
    ASSERT_EQ(pts.size(), 3 * n);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < 3; ++c)
            EXPECT_EQ(pts[3 * i + c], fr.points[i][c]) << "point " << i << " comp " << c;
    const auto conn =
        read_dataset<std::int64_t>(f, "/connectivity", H5T_NATIVE_INT64, H5T_INTEGER, {n});
    for (std::size_t i = 0; i < conn.size(); ++i)
        EXPECT_EQ(conn[i], static_cast<std::int64_t>(i));
    for (const auto& fd : fr.fields) {
        const std::string p = "/fields/" + fd.name;
        std::vector<hsize_t> dims = {n};
        if (fd.components == 3)
            dims.push_back(3);
        if (fd.type == FieldType::Float64) {
            const auto v = read_dataset<double>(f, p.c_str(), H5T_NATIVE_DOUBLE, H5T_FLOAT, dims);
            EXPECT_EQ(v, fd.f64) << p;
        } else {
            const auto v =
                read_dataset<std::int32_t>(f, p.c_str(), H5T_NATIVE_INT32, H5T_INTEGER, dims);
            EXPECT_EQ(v, fd.i32) << p;
        }
    }
    EXPECT_EQ(H5Fget_obj_count(f, H5F_OBJ_ALL), 1); // only the file itself is open
    EXPECT_GE(H5Fclose(f), 0);
}

template <int Dim>
void roundtrip(const std::string& name, bool walls) {
    const fs::path dir = fresh_dir(name);
    Hdf5SeriesWriter w(dir, name);
    std::vector<OutputFrame> written;
    for (int f = 0; f < 3; ++f) {
        auto ps = sample<Dim>(25 + f, f); // the particle count may change between frames
        auto fr = make_frame(ps, 0.1 * f + 1.0 / 3.0, 100 + f, all_fields, walls);
        std::vector<double> extra(fr.size());
        for (std::size_t i = 0; i < extra.size(); ++i)
            extra[i] = 1.0 / (i + 1.0);
        fr.add_scalar("mls_condition", extra);
        const auto path = w.write(fr);
        EXPECT_EQ(path, dir / (name + "_00000" + std::to_string(f) + ".h5"));
        written.push_back(fr);
    }
    for (int f = 0; f < 3; ++f)
        expect_file_matches(dir / (name + "_00000" + std::to_string(f) + ".h5"),
                            written[static_cast<std::size_t>(f)]);

    const std::string x = slurp(dir / (name + ".xdmf"));
    EXPECT_NE(x.find("GridType=\"Collection\" CollectionType=\"Temporal\""), std::string::npos);
    EXPECT_EQ(count(x, "<Time Value="), 3u);
    EXPECT_EQ(count(x, "TopologyType=\"Polyvertex\""), 3u);
    EXPECT_EQ(count(x, "GeometryType=\"XYZ\""), 3u);
    EXPECT_EQ(count(x, ":/connectivity</DataItem>"), 3u);
    EXPECT_EQ(count(x, "Name=\"mls_condition\""), 3u);
    for (int f = 0; f < 3; ++f) {
        const std::string file = name + "_00000" + std::to_string(f) + ".h5";
        EXPECT_TRUE(fs::exists(dir / file));
        EXPECT_NE(x.find(file + ":/points"), std::string::npos);
        EXPECT_NE(x.find("NumberOfElements=\"" + std::to_string(written[f].size()) + "\""),
                  std::string::npos);
    }
    const auto listed = Hdf5SeriesWriter::read_xdmf(dir / (name + ".xdmf"));
    ASSERT_EQ(listed.size(), 3u);
    for (int f = 0; f < 3; ++f) {
        EXPECT_EQ(listed[f].first, written[f].time); // full precision in the XML
        EXPECT_EQ(listed[f].second, name + "_00000" + std::to_string(f) + ".h5");
    }
    // No temporary left behind.
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_NE(e.path().extension(), ".tmp") << "leftover " << e.path();
}

} // namespace

TEST(IoHdf5, RoundTrip2D) {
    roundtrip<2>("h5_2d", true);
}
TEST(IoHdf5, RoundTrip3D) {
    roundtrip<3>("h5_3d", false);
}

TEST(IoHdf5, ResumeKeepsEarlierFrames) {
    const fs::path dir = fresh_dir("resume");
    {
        Hdf5SeriesWriter w(dir, "r");
        for (int f = 0; f < 2; ++f)
            w.write(make_frame(sample<2>(10, f), f * 0.5, f, {"pressure", "kind"}, true));
    }
    const auto existing = Hdf5SeriesWriter::read_xdmf(dir / "r.xdmf");
    ASSERT_EQ(existing.size(), 2u);
    Hdf5SeriesWriter w(dir, "r", existing);
    const auto fr = make_frame(sample<2>(10, 2), 1.0, 2, {"pressure", "kind"}, true);
    EXPECT_EQ(w.write(fr), dir / "r_000002.h5");
    const std::string x = slurp(dir / "r.xdmf");
    EXPECT_EQ(count(x, "<Time Value="), 3u);
    EXPECT_EQ(count(x, "Name=\"pressure\""), 3u); // the old frames are still fully described
    EXPECT_EQ(count(x, "Name=\"kind\" AttributeType=\"Scalar\" Center=\"Node\">\n          "
                       "<DataItem Dimensions=\"10\" NumberType=\"Int\" Precision=\"4\""),
              3u);
    expect_file_matches(dir / "r_000002.h5", fr);
}

TEST(IoHdf5, NonFiniteWritesNothing) {
    const fs::path dir = fresh_dir("nan");
    Hdf5SeriesWriter w(dir, "n");
    auto ps = sample<3>(5, 0);
    ps.density[3] = std::numeric_limits<double>::infinity();
    const auto fr = make_frame(ps, 0.25, 1, {"density"}, true);
    try {
        w.write(fr);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("density"), std::string::npos) << msg;
        EXPECT_NE(msg.find("particle 3"), std::string::npos) << msg;
        EXPECT_NE(msg.find("0.25"), std::string::npos) << msg;
    }
    EXPECT_TRUE(fs::is_empty(dir));
}

TEST(IoHdf5, UnwritableDirectoryNamesThePath) {
    const fs::path dir = fresh_dir("blocked");
    fs::create_directories(dir);
    std::ofstream(dir / "file") << "x";
    try {
        Hdf5SeriesWriter w(dir / "file" / "sub", "b");
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find((dir / "file" / "sub").string()), std::string::npos)
            << e.what();
    }
}
