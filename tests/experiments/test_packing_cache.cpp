// The settled-packing cache (issue 15, item 5): a checksum over its data, a check of its spheres
// when it is loaded, and a lock so that two commands never prepare the same file at once.
// The packings here are lattices (no settling), so that every expected number is by hand.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <thread>

#include "catalog.hpp"
#include "fidelity.hpp"
#include "flume.hpp"
#include "io/h5.hpp"
#include "process.hpp"
#include "scratch.hpp"

namespace fs = std::filesystem;
using namespace bb;
using namespace bb::exp;
using namespace bb::test;

namespace {

// The smoke profile's 10 mm block: 2402 spheres (a quarter of 13.3 kg of 10 mm spheres of
// 2650 kg/m3) on a lattice 10.5 mm apart from 5.25 mm off the walls: 38 x 9 per layer in the
// 0.4 m x 0.1 m block, 0.5 mm apart, 0.25 mm off the walls.
Packing lattice(const Case& c, const Fidelity& f) {
    Packing p;
    p.key = packing_key(c, f);
    const long n = particle_count(c, f);
    const double s = 0.0105, r = 0.005;
    for (long k = 0; k < n; ++k) {
        const long ix = k % 38, iy = (k / 38) % 9, iz = k / (38 * 9);
        p.pos.push_back({0.00525 + ix * s, -0.05 + 0.00525 + iy * s, 0.00525 + iz * s});
        p.radius.push_back(r);
        p.species.push_back(0);
    }
    p.height = 0.00525 + 7 * s + r;
    p.settle_time = 0.25;
    return p;
}

// Moves one sphere inside the file, leaving every attribute (the checksum too) as it was:
// what a corrupted or hand-edited cache file looks like.
void move_sphere_in_file(const std::string& path, size_t i, double dx) {
    size_t rows = 0, cols = 0;
    std::vector<double> x;
    {
        h5::File f = h5::File::open(path);
        x = f.read2d("position", rows, cols);
    }
    x[3 * i] += dx;
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    const hid_t d = H5Dopen2(f, "position", H5P_DEFAULT);
    H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, x.data());
    H5Dclose(d);
    H5Fclose(f);
}

struct CacheTest : ::testing::Test {
    const Case& c = find_case("mono-d10-a35-free");
    const Fidelity f = load_fidelity("smoke");
    fs::path dir = scratch_dir("packing_cache");
    std::string path = packing_path(c, f, dir.string());
    std::string why;
    bool no_checksum = false;
    Packing loaded;
    void TearDown() override { fs::remove_all(dir); }
};

}  // namespace

TEST_F(CacheTest, ALatticeIsAValidStartAndRoundTrips) {
    const Packing p = lattice(c, f);
    ASSERT_EQ(p.pos.size(), 2402u);
    EXPECT_EQ(packing_problem(p, c, f), "");
    write_packing_cache(path, p);
    Packing q;
    ASSERT_TRUE(read_packing_cache(path, c, f, q, why, no_checksum)) << why;
    EXPECT_FALSE(no_checksum);
    EXPECT_EQ(q.pos.size(), p.pos.size());
    EXPECT_EQ(q.pos[2401].z, p.pos[2401].z);
}

TEST_F(CacheTest, ASphereMovedHalfAMillimetreFailsTheChecksum) {
    write_packing_cache(path, lattice(c, f));
    // 0.5 mm is inside the lattice's 0.5 mm gap: the spheres are still a valid start, only the
    // checksum can tell (it moved N_Fr from 8.103 to 8.253 in the run).
    move_sphere_in_file(path, 100, 5e-4);
    EXPECT_FALSE(read_packing_cache(path, c, f, loaded, why, no_checksum));
    EXPECT_TRUE(has(why, "checksum mismatch")) << why;
}

TEST_F(CacheTest, SpheresThatCannotStartARunAreNamed) {
    // Sphere 1 moved onto sphere 0 (1 mm apart: overlap (10 - 1) / 5 = 180 % of a radius), with
    // a checksum that matches: the check of the spheres, not the checksum, refuses it.
    Packing p = lattice(c, f);
    p.pos[1] = {p.pos[0].x + 0.001, p.pos[0].y, p.pos[0].z};
    write_packing_cache(path, p);
    EXPECT_FALSE(read_packing_cache(path, c, f, loaded, why, no_checksum));
    EXPECT_TRUE(has(why, "spheres 0 and 1 overlap by 180 %")) << why;
    // Sphere 5 sunk to z = 2 mm: (5 - 2) / 5 = 60 % of its radius into the base.
    p = lattice(c, f);
    p.pos[5].z = 0.002;
    EXPECT_TRUE(has(packing_problem(p, c, f), "sphere 5 reaches 60 % of its radius into the base"));
    // A sphere missing: the case needs 2402.
    p = lattice(c, f);
    p.pos.pop_back();
    p.radius.pop_back();
    p.species.pop_back();
    EXPECT_TRUE(has(packing_problem(p, c, f), "holds 2401 spheres of species 0, the case 2402"));
    // A sphere of the wrong size.
    p = lattice(c, f);
    p.radius[7] = 0.004;
    EXPECT_TRUE(has(packing_problem(p, c, f), "sphere 7 has radius"));
}

TEST_F(CacheTest, AnOlderFileWithoutChecksumIsCheckedAndGivenOne) {
    const Packing p = lattice(c, f);
    {
        h5::AtomicFile out(path);  // the format before checksums
        std::vector<double> x;
        std::vector<long long> sp(p.pos.size(), 0);
        for (const auto& v : p.pos) x.insert(x.end(), {v.x, v.y, v.z});
        out.file().write2d("position", x, p.pos.size(), 3);
        out.file().write("radius", p.radius);
        out.file().write_int("species", sp);
        out.file().attr("key", p.key);
        out.file().attr("height", p.height);
        out.file().attr("settle_time", p.settle_time);
        out.file().attr("complete", 1.0);
        out.commit();
    }
    ASSERT_TRUE(read_packing_cache(path, c, f, loaded, why, no_checksum)) << why;
    EXPECT_TRUE(no_checksum);
    const Packing q = settled_packing(c, f, dir.string(), 1, false);
    EXPECT_EQ(q.pos[3].x, p.pos[3].x);
    EXPECT_TRUE(h5::File::open(path).has_attr("checksum"));
}

// Two commands needing the same packing: the second waits on the lock while the first prepares
// it, then loads what the first wrote instead of preparing its own. The first is a child process
// that holds the lock for 0.5 s and then writes the lattice.
TEST_F(CacheTest, ASecondPreparerWaitsForTheFirstAndLoadsItsFile) {
    const Packing p = lattice(c, f);
    int fds[2];
    ASSERT_EQ(pipe(fds), 0);
    const pid_t first = fork();
    if (first == 0) {
        const FileLock lock(path + ".lock", "");
        const char locked = 1;
        if (write(fds[1], &locked, 1) != 1) _exit(1);
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        write_packing_cache(path, p);
        _exit(0);
    }
    close(fds[1]);
    char locked = 0;
    ASSERT_EQ(read(fds[0], &locked, 1), 1);
    close(fds[0]);
    const auto t0 = std::chrono::steady_clock::now();
    const Packing q = settled_packing(c, f, dir.string(), 1, false);
    const double waited =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // It waited for the first (0.5 s less the time to get here) and then loaded the lattice: a
    // packing of its own would have settled into another arrangement.
    EXPECT_GT(waited, 0.3);
    ASSERT_EQ(q.pos.size(), p.pos.size());
    EXPECT_EQ(q.pos[2401].z, p.pos[2401].z);
    EXPECT_EQ(q.settle_time, p.settle_time);
    int st = 0;
    ASSERT_EQ(waitpid(first, &st, 0), first);
    EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) == 0);
}

// Issue 28, item 8: the block's height and settling time were outside the cache's checksum; an
// edited height was loaded and used (it places the release).
TEST_F(CacheTest, AnEditedHeightFailsTheChecksum) {
    Packing p = lattice(c, f);
    p.height = 0.0612345678901;  // a value whose bytes appear once in the file
    write_packing_cache(path, p);
    ASSERT_TRUE(read_packing_cache(path, c, f, loaded, why, no_checksum)) << why;
    ASSERT_FALSE(no_checksum);
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    const double was = p.height, edited = 0.07;
    const size_t at = bytes.find(std::string(reinterpret_cast<const char*>(&was), sizeof was));
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at, sizeof edited, reinterpret_cast<const char*>(&edited), sizeof edited);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    EXPECT_FALSE(read_packing_cache(path, c, f, loaded, why, no_checksum))
        << "loaded, height " << loaded.height;
    EXPECT_NE(why.find("checksum"), std::string::npos) << why;
}
