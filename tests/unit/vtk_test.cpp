// VTK XML output: a hand-built snapshot written as .vtu/.pvd, checked structurally here and
// read back by VTK itself (Debian's python3-vtk9) for counts, values and rod orientation.
#include "intrude/io/vtk.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numbers>
#include <sstream>

namespace intrude {
namespace {

namespace fs = std::filesystem;

// Reads the files back with vtkXMLUnstructuredGridReader; every VTK warning or error fails it.
constexpr const char* kCheckScript = R"PY(
import math, os, sys, xml.etree.ElementTree as ET
import vtk

D = sys.argv[1]
log = vtk.vtkStringOutputWindow()
vtk.vtkOutputWindow.SetInstance(log)
failures = []

def check(cond, what):
    if not cond:
        failures.append(what)

def close(a, b, tol=1e-12):
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))

def read(name):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(D, name))
    r.Update()
    g = r.GetOutput()
    check(log.GetOutput() == "", name + ": VTK reported: " + log.GetOutput())
    return g

def array(g, where, name):
    a = (g.GetPointData() if where == "point" else g.GetCellData()).GetArray(name)
    check(a is not None, "missing %s array %s" % (where, name))
    return a

# --- particles ---
g = read("particles.vtu")
print("particles.vtu: %d points, %d cells" % (g.GetNumberOfPoints(), g.GetNumberOfCells()))
check(g.GetNumberOfPoints() == 3 and g.GetNumberOfCells() == 3, "particle counts")
check(all(g.GetCellType(i) == vtk.VTK_VERTEX for i in range(3)), "particle cell types")
ids = array(g, "point", "id")
check(ids.GetDataTypeAsString() == "unsigned int", "id type " + ids.GetDataTypeAsString())
check([int(ids.GetValue(i)) for i in range(3)] == IDS, "ids")
rad = array(g, "point", "radius")
print("  radius of particle 2 = %.17g (expected %.17g)" % (rad.GetValue(2), R2))
check(close(rad.GetValue(2), R2), "radius[2]")
check(close(array(g, "point", "diameter").GetValue(2), 2 * R2), "diameter[2]")
sp = array(g, "point", "speed")
print("  speed of particle 1 = %.17g (expected %.17g)" % (sp.GetValue(1), SPEED1))
check(close(sp.GetValue(1), SPEED1), "speed[1]")
v = array(g, "point", "velocity")
check(v.GetNumberOfComponents() == 3 and all(close(a, b) for a, b in zip(v.GetTuple3(1), V1)),
      "velocity[1]")
w = array(g, "point", "angular_velocity")
check(all(close(a, b) for a, b in zip(w.GetTuple3(2), W2)), "angular_velocity[2]")
check(all(close(a, b) for a, b in zip(g.GetPoint(0), P0)), "position[0]")
tv = g.GetFieldData().GetArray("TimeValue")
check(tv is not None and close(tv.GetValue(0), TIME), "TimeValue")

# --- contacts ---
g = read("contacts.vtu")
print("contacts.vtu: %d points, %d cells" % (g.GetNumberOfPoints(), g.GetNumberOfCells()))
check(g.GetNumberOfPoints() == 5 and g.GetNumberOfCells() == 4, "contact counts")
check(all(g.GetCellType(i) == vtk.VTK_LINE for i in range(4)), "contact cell types")
fn = array(g, "cell", "normal_force")
print("  normal_force of contact 0 = %.17g (expected %.17g)" % (fn.GetValue(0), FN0))
check(close(fn.GetValue(0), FN0), "normal_force[0]")
kind = array(g, "cell", "kind")
kinds = [int(kind.GetValue(i)) for i in range(4)]
print("  kind =", kinds)
check(kinds == [0, 0, 1, 2], "kind")
ft = array(g, "cell", "tangential_force")
check(all(close(a, b) for a, b in zip(ft.GetTuple3(3), FT3)), "tangential_force[3]")
def ends(i):
    c = g.GetCell(i)
    return [g.GetPoint(c.GetPointId(k)) for k in range(2)]
for i, (a, b) in enumerate(ENDS):
    e = ends(i)
    check(all(close(x, y) for x, y in zip(e[0], a)) and all(close(x, y) for x, y in zip(e[1], b)),
          "ends of contact %d: %s" % (i, e))

# --- rods ---
g = read("rods.vtu")
print("rods.vtu: %d points, %d cells" % (g.GetNumberOfPoints(), g.GetNumberOfCells()))
check(g.GetNumberOfPoints() == 8 + 96 and g.GetNumberOfCells() == 6 + 50, "rod counts")
rod = array(g, "cell", "rod")
check([int(rod.GetValue(i)) for i in range(56)] == [0] * 6 + [1] * 50, "rod index")
types = [g.GetCellType(i) for i in range(56)]
check(types == [vtk.VTK_QUAD] * 54 + [vtk.VTK_POLYGON] * 2, "rod cell types")
# Signed volume by the divergence theorem: positive and exact only for a closed surface with
# every face oriented outwards.
vol = [0.0, 0.0]
for i in range(56):
    c = g.GetCell(i)
    p = [g.GetPoint(c.GetPointId(k)) for k in range(c.GetNumberOfPoints())]
    for k in range(1, len(p) - 1):
        a, b, q = p[0], p[k], p[k + 1]
        vol[int(rod.GetValue(i))] += (a[0] * (b[1] * q[2] - b[2] * q[1])
                                      - a[1] * (b[0] * q[2] - b[2] * q[0])
                                      + a[2] * (b[0] * q[1] - b[1] * q[0])) / 6.0
print("  volumes = %.9g, %.9g (expected %.9g, %.9g)" % (vol[0], vol[1], VOL[0], VOL[1]))
check(close(vol[0], VOL[0], 1e-9) and close(vol[1], VOL[1], 1e-9), "rod volumes")

# --- empty snapshot: no contacts, no rods ---
for name in ("empty_contacts.vtu", "empty_rods.vtu"):
    g = read(name)
    check(g.GetNumberOfCells() == 0 and g.GetNumberOfPoints() == 0, name + " not empty")
print("empty files: read, 0 cells")

# --- several compression blocks per array ---
g = read("big_particles.vtu")
n = g.GetNumberOfPoints()
rad = array(g, "point", "radius")
sp = array(g, "point", "speed")
print("big_particles.vtu: %d points, radius[-1] = %.17g, speed[-1] = %.17g"
      % (n, rad.GetValue(n - 1), sp.GetValue(n - 1)))
check(n == BIG and g.GetNumberOfCells() == BIG, "big counts")
check(all(close(rad.GetValue(i), 1e-3 + 1e-7 * i) for i in range(n)), "big radius")
check(all(close(sp.GetValue(i), 1e-4 * i) for i in range(n)), "big speed")
check(all(close(g.GetPoint(i)[1], math.sin(i)) for i in range(n)), "big positions")

# --- collection ---
root = ET.parse(os.path.join(D, "particles.pvd")).getroot()
check(root.get("type") == "Collection", "pvd type")
sets = root.find("Collection").findall("DataSet")
steps = [(float(s.get("timestep")), s.get("file")) for s in sets]
print("particles.pvd:", steps)
check(steps == PVD, "pvd entries")
for _, f in steps:
    check(read(f).GetNumberOfPoints() == 3, "pvd entry " + f)

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
)PY";

constexpr std::uint32_t kBig = 5000;

int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string py(const Vec3& v) { return fmt::format("({}, {}, {})", v.x, v.y, v.z); }

class VtkOutput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("intrude_vtk_unit_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);

    // Ids not equal to positions, so contacts must be looked up by id.
    s_.time = 1.25;
    s_.depth = 0.02;
    s_.label = "z=2cm";
    s_.id = {4, 7, 9};
    s_.position = {{0.0, 0.0, 0.001}, {0.0024, 0.0, 0.001}, {0.0024, 0.0, 0.0045}};
    s_.velocity = {{0.0, 0.0, -0.1}, {0.3, -0.4, 1.2}, {0.0, 0.0, 0.0}};
    s_.angular_velocity = {{1.0, 0.0, 0.0}, {0.0, 2.0, 0.0}, {-3.0, 0.5, 7.0}};
    s_.radius = {0.001, 0.0015, 0.002};
    s_.body_names = {"floor", "wall_x0", "wall_x1", "rod0", "rod1"};
    s_.contacts = {
        {4, 7, {0.0011, 0.0, 0.001}, 0.125, {0.0, 0.01, 0.0}},
        {7, 9, {0.0024, 0.0, 0.0026}, 0.5, {0.02, 0.0, 0.0}},
        {4, -1, {0.0, 0.0, 0.0}, 0.02, {0.001, 0.0, 0.0}},       // floor
        {9, -4, {0.0024, 0.0, 0.0066}, 0.75, {-0.1, 0.2, 0.0}},  // rod0
    };
    s_.rods = {{true, {0.0, 0.0, 0.05}, 0.01, 0.1}, {false, {0.0, 0.03, 0.05}, 0.012, 0.08}};
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write_all() {
    write_particles_vtu((dir_ / "particles.vtu").string(), s_);
    write_contacts_vtu((dir_ / "contacts.vtu").string(), s_);
    write_rods_vtu((dir_ / "rods.vtu").string(), s_);
    Snapshot empty;
    write_contacts_vtu((dir_ / "empty_contacts.vtu").string(), empty);
    write_rods_vtu((dir_ / "empty_rods.vtu").string(), empty);
    // Big enough for several 32 KiB compression blocks per array.
    Snapshot big;
    for (std::uint32_t i = 0; i < kBig; ++i) {
      big.id.push_back(i);
      big.position.push_back({1e-3 * i, std::sin(i), std::cos(i)});
      big.velocity.push_back({0.0, 0.0, 1e-4 * i});
      big.angular_velocity.push_back({});
      big.radius.push_back(1e-3 + 1e-7 * i);
    }
    write_particles_vtu((dir_ / "big_particles.vtu").string(), big);
    write_pvd((dir_ / "particles.pvd").string(), {{0.0, "particles.vtu"}, {1.25, "particles.vtu"}});
  }

  fs::path dir_;
  Snapshot s_;
};

TEST_F(VtkOutput, FilesAreCompressedAppendedUnstructuredGrids) {
  write_all();
  for (const char* name : {"particles.vtu", "contacts.vtu", "rods.vtu", "empty_rods.vtu"}) {
    SCOPED_TRACE(name);
    const std::string text = slurp(dir_ / name);
    ASSERT_EQ(text.rfind("<?xml", 0), 0u);
    const std::size_t head = text.find("<VTKFile ");
    ASSERT_NE(head, std::string::npos);
    const std::string tag = text.substr(head, text.find('>', head) - head);
    EXPECT_NE(tag.find("type=\"UnstructuredGrid\""), std::string::npos);
    EXPECT_NE(tag.find("byte_order=\"LittleEndian\""), std::string::npos);
    EXPECT_NE(tag.find("header_type=\"UInt64\""), std::string::npos);
    EXPECT_NE(tag.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
    const std::string open = "<AppendedData encoding=\"raw\">";
    const std::size_t data = text.find(open);
    ASSERT_NE(data, std::string::npos);
    const std::size_t mark = text.find_first_not_of(" \n", data + open.size());
    ASSERT_EQ(text[mark], '_');
    EXPECT_EQ(text.substr(text.size() - 11), "</VTKFile>\n");

    // The array at offset 0 is TimeValue: one block of one double.
    std::uint64_t header[4];
    std::memcpy(header, text.data() + mark + 1, sizeof header);
    EXPECT_EQ(header[0], 1u);
    EXPECT_EQ(header[2], sizeof(double));
    double t = -1;
    uLongf out = sizeof t;
    ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(&t), &out,
                         reinterpret_cast<const Bytef*>(text.data() + mark + 1 + sizeof header),
                         static_cast<uLong>(header[3])),
              Z_OK);
    EXPECT_EQ(out, sizeof t);
    EXPECT_EQ(t, std::string(name).starts_with("empty") ? 0.0 : s_.time);
  }
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_FALSE(e.path().string().ends_with(".tmp")) << "left behind: " << e.path();
  const std::string pvd = slurp(dir_ / "particles.pvd");
  EXPECT_NE(pvd.find("type=\"Collection\""), std::string::npos);
  EXPECT_NE(pvd.find("timestep=\"1.25\""), std::string::npos);
}

TEST_F(VtkOutput, ContactsNeedKnownParticlesAndBodies) {
  Snapshot bad = s_;
  bad.contacts[1].b = 8;  // no particle 8
  EXPECT_THROW(write_contacts_vtu((dir_ / "bad.vtu").string(), bad), std::invalid_argument);
  bad = s_;
  bad.contacts[3].b = -6;  // body 5 has no name
  EXPECT_THROW(write_contacts_vtu((dir_ / "bad.vtu").string(), bad), std::invalid_argument);
  bad = s_;
  bad.radius.pop_back();
  EXPECT_THROW(write_particles_vtu((dir_ / "bad.vtu").string(), bad), std::invalid_argument);
}

TEST_F(VtkOutput, VtkReadsThemBack) {
  if (run("/usr/bin/python3 -c 'import vtk' >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import vtk (apt-get install python3-vtk9)";
  write_all();

  const auto& p = s_.position;
  const double r = 0.5 * s_.rods[1].width;
  const double n = 48;
  std::string constants = fmt::format(
      "IDS = [4, 7, 9]\nR2 = {}\nSPEED1 = {}\nV1 = {}\nW2 = {}\nP0 = {}\nTIME = {}\n"
      "FN0 = {}\nFT3 = {}\n",
      s_.radius[2], norm(s_.velocity[1]), py(s_.velocity[1]), py(s_.angular_velocity[2]), py(p[0]),
      s_.time, s_.contacts[0].normal_force, py(s_.contacts[3].tangential_force));
  constants +=
      fmt::format("ENDS = [({}, {}), ({}, {}), ({}, {}), ({}, {})]\n", py(p[0]), py(p[1]), py(p[1]),
                  py(p[2]), py(p[0]), py(s_.contacts[2].point), py(p[2]), py(s_.contacts[3].point));
  constants += fmt::format(
      "BIG = {}\nVOL = ({}, {})\nPVD = [(0.0, 'particles.vtu'), (1.25, 'particles.vtu')]\n", kBig,
      s_.rods[0].width * s_.rods[0].width * s_.rods[0].length,
      0.5 * n * r * r * std::sin(2 * std::numbers::pi / n) * s_.rods[1].length);
  const fs::path script = dir_ / "check_vtk.py";
  std::ofstream(script) << constants << kCheckScript;

  const fs::path log = dir_ / "check_vtk.log";
  const int rc = run("/usr/bin/python3 '" + script.string() + "' '" + dir_.string() + "' > '" +
                     log.string() + "' 2>&1");
  std::cout << slurp(log);
  EXPECT_EQ(rc, 0) << "VTK read-back failed; see the output above";
}

}  // namespace
}  // namespace intrude
