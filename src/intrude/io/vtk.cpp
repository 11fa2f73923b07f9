// VTK XML writers: UnstructuredGrid .vtu files with zlib-compressed appended binary arrays
// (UInt64 block headers, as vtkXMLWriter writes them) and .pvd collections.
#include "intrude/io/vtk.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include "intrude/core/atomic_file.hpp"

namespace intrude {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the VTK writers declare byte_order=\"LittleEndian\" and write host order");
static_assert(sizeof(Vec3) == 3 * sizeof(double) && std::is_standard_layout_v<Vec3>,
              "Vec3 arrays are written as packed triples of doubles");

constexpr std::size_t kBlockSize = 32768;  // uncompressed bytes per zlib block (VTK's default)
constexpr int kCylinderSides = 48;

constexpr std::uint8_t kVtkVertex = 1;
constexpr std::uint8_t kVtkLine = 3;
constexpr std::uint8_t kVtkTriangle = 5;
constexpr std::uint8_t kVtkPolygon = 7;
constexpr std::uint8_t kVtkQuad = 9;

template <class T>
constexpr const char* vtk_type_name() {
  if constexpr (std::is_same_v<T, std::uint8_t>)
    return "UInt8";
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return "Int32";
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return "UInt32";
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return "Int64";
  else if constexpr (std::is_same_v<T, double>)
    return "Float64";
  else
    static_assert(sizeof(T) == 0, "no VTK type for this element type");
}

// One array in the appended block: [UInt64 nblocks, block size, size of the last block if it
// is partial (else 0), compressed size of each block], then the blocks' zlib streams.
std::string compress_blocks(const void* data, std::size_t bytes) {
  const auto* src = static_cast<const unsigned char*>(data);
  const std::size_t nblocks = (bytes + kBlockSize - 1) / kBlockSize;
  std::vector<std::uint64_t> header{nblocks, kBlockSize, bytes % kBlockSize};
  std::string streams;
  std::vector<unsigned char> buf(compressBound(kBlockSize));
  for (std::size_t b = 0; b < nblocks; ++b) {
    const std::size_t n = std::min(kBlockSize, bytes - b * kBlockSize);
    uLongf out = static_cast<uLongf>(buf.size());
    if (compress2(buf.data(), &out, src + b * kBlockSize, static_cast<uLong>(n),
                  Z_DEFAULT_COMPRESSION) != Z_OK)
      throw std::runtime_error("zlib compression failed");
    header.push_back(out);
    streams.append(reinterpret_cast<const char*>(buf.data()), out);
  }
  std::string blob(header.size() * sizeof(std::uint64_t), '\0');
  std::memcpy(blob.data(), header.data(), blob.size());
  return blob + streams;
}

struct DataArray {
  std::string name;
  const char* type;
  int components;
  std::size_t tuples;
  std::string blob;  // compressed, with its block header
};

template <class T>
DataArray make_array(std::string name, const std::vector<T>& v) {
  return {std::move(name), vtk_type_name<T>(), 1, v.size(),
          compress_blocks(v.data(), v.size() * sizeof(T))};
}

DataArray make_array(std::string name, const std::vector<Vec3>& v) {
  return {std::move(name), vtk_type_name<double>(), 3, v.size(),
          compress_blocks(v.data(), v.size() * sizeof(Vec3))};
}

struct Grid {
  std::vector<Vec3> points;
  std::vector<std::int64_t> connectivity;
  std::vector<std::int64_t> offsets;  // end of each cell in connectivity
  std::vector<std::uint8_t> types;
  std::vector<DataArray> point_data, cell_data;

  void add_cell(std::uint8_t type, std::initializer_list<std::int64_t> ids) {
    connectivity.insert(connectivity.end(), ids.begin(), ids.end());
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
    types.push_back(type);
  }
};

std::string format_double(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void write_grid(const std::string& path, double time, const Grid& g) {
  std::vector<const DataArray*> appended;  // in the order of their offsets
  std::string xml;
  std::uint64_t offset = 0;
  auto declare = [&](const DataArray& a, const std::string& indent, bool field) {
    xml += indent + "<DataArray type=\"" + a.type + "\" Name=\"" + xml_escape(a.name) +
           "\" NumberOfComponents=\"" + std::to_string(a.components) + "\"";
    if (field) xml += " NumberOfTuples=\"" + std::to_string(a.tuples) + "\"";
    xml += " format=\"appended\" offset=\"" + std::to_string(offset) + "\"/>\n";
    offset += a.blob.size();
    appended.push_back(&a);
  };
  const DataArray time_value = make_array("TimeValue", std::vector<double>{time});
  const DataArray points = make_array("Points", g.points);
  const DataArray connectivity = make_array("connectivity", g.connectivity);
  const DataArray offsets = make_array("offsets", g.offsets);
  const DataArray types = make_array("types", g.types);

  xml += "<?xml version=\"1.0\"?>\n";
  xml +=
      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\" compressor=\"vtkZLibDataCompressor\">\n";
  xml += "  <UnstructuredGrid>\n";
  xml += "    <FieldData>\n";
  declare(time_value, "      ", true);
  xml += "    </FieldData>\n";
  xml += "    <Piece NumberOfPoints=\"" + std::to_string(g.points.size()) + "\" NumberOfCells=\"" +
         std::to_string(g.types.size()) + "\">\n";
  xml += "      <PointData>\n";
  for (const auto& a : g.point_data) declare(a, "        ", false);
  xml += "      </PointData>\n";
  xml += "      <CellData>\n";
  for (const auto& a : g.cell_data) declare(a, "        ", false);
  xml += "      </CellData>\n";
  xml += "      <Points>\n";
  declare(points, "        ", false);
  xml += "      </Points>\n";
  xml += "      <Cells>\n";
  declare(connectivity, "        ", false);
  declare(offsets, "        ", false);
  declare(types, "        ", false);
  xml += "      </Cells>\n";
  xml += "    </Piece>\n";
  xml += "  </UnstructuredGrid>\n";
  xml += "  <AppendedData encoding=\"raw\">\n   _";

  write_atomically(
      path,
      [&](std::ostream& o) {
        o << xml;
        for (const DataArray* a : appended)
          o.write(a->blob.data(), static_cast<std::streamsize>(a->blob.size()));
        o << "\n  </AppendedData>\n</VTKFile>\n";
      },
      true);
}

void check_particle_arrays(const Snapshot& s) {
  const std::size_t n = s.id.size();
  if (s.position.size() != n || s.velocity.size() != n || s.angular_velocity.size() != n ||
      s.radius.size() != n)
    throw std::invalid_argument("snapshot particle arrays differ in length");
}

}  // namespace

void write_particles_vtu(const std::string& path, const Snapshot& s) {
  check_particle_arrays(s);
  const std::size_t n = s.id.size();
  Grid g;
  g.points = s.position;
  g.connectivity.resize(n);
  g.offsets.resize(n);
  g.types.assign(n, kVtkVertex);
  std::vector<double> diameter(n), speed(n);
  for (std::size_t i = 0; i < n; ++i) {
    g.connectivity[i] = static_cast<std::int64_t>(i);
    g.offsets[i] = static_cast<std::int64_t>(i + 1);
    diameter[i] = 2.0 * s.radius[i];
    speed[i] = norm(s.velocity[i]);
  }
  g.point_data.push_back(make_array("id", s.id));
  g.point_data.push_back(make_array("radius", s.radius));
  g.point_data.push_back(make_array("diameter", diameter));
  g.point_data.push_back(make_array("velocity", s.velocity));
  g.point_data.push_back(make_array("angular_velocity", s.angular_velocity));
  g.point_data.push_back(make_array("speed", speed));
  write_grid(path, s.time, g);
}

void write_contacts_vtu(const std::string& path, const Snapshot& s) {
  check_particle_arrays(s);
  std::unordered_map<std::uint32_t, std::size_t> index_of;
  index_of.reserve(s.id.size());
  for (std::size_t i = 0; i < s.id.size(); ++i) index_of.emplace(s.id[i], i);
  auto particle = [&](std::int64_t id) {
    const auto it = id >= 0 && id <= std::int64_t{UINT32_MAX}
                        ? index_of.find(static_cast<std::uint32_t>(id))
                        : index_of.end();
    if (it == index_of.end())
      throw std::invalid_argument("contact refers to particle " + std::to_string(id) +
                                  ", which is not in the snapshot");
    return it->second;
  };

  // Particles that touch anything get one shared point each, in snapshot order.
  std::vector<std::int64_t> point_of(s.id.size(), -1);
  for (const auto& c : s.contacts) {
    point_of[particle(c.a)] = 0;
    if (c.b >= 0) point_of[particle(c.b)] = 0;
  }
  Grid g;
  for (std::size_t i = 0; i < s.id.size(); ++i)
    if (point_of[i] == 0) {
      point_of[i] = static_cast<std::int64_t>(g.points.size());
      g.points.push_back(s.position[i]);
    }

  const std::size_t m = s.contacts.size();
  std::vector<double> normal_force(m);
  std::vector<Vec3> tangential_force(m);
  std::vector<std::int32_t> kind(m);
  for (std::size_t k = 0; k < m; ++k) {
    const ContactRecord& c = s.contacts[k];
    normal_force[k] = c.normal_force;
    tangential_force[k] = c.tangential_force;
    const std::int64_t pa = point_of[particle(c.a)];
    if (c.b >= 0) {
      kind[k] = 0;
      g.add_cell(kVtkLine, {pa, point_of[particle(c.b)]});
      continue;
    }
    const std::int64_t body = -(c.b + 1);
    if (body >= static_cast<std::int64_t>(s.body_names.size()))
      throw std::invalid_argument("contact refers to body " + std::to_string(body) +
                                  ", which has no name in the snapshot");
    kind[k] = s.body_names[static_cast<std::size_t>(body)].starts_with("rod") ? 2 : 1;
    g.add_cell(kVtkLine, {pa, static_cast<std::int64_t>(g.points.size())});
    g.points.push_back(c.point);
  }
  g.cell_data.push_back(make_array("normal_force", normal_force));
  g.cell_data.push_back(make_array("tangential_force", tangential_force));
  g.cell_data.push_back(make_array("kind", kind));
  write_grid(path, s.time, g);
}

void write_rods_vtu(const std::string& path, const Snapshot& s) {
  Grid g;
  std::vector<std::int32_t> rod;
  for (std::size_t r = 0; r < s.rods.size(); ++r) {
    const RodGeometry& geo = s.rods[r];
    const auto base = static_cast<std::int64_t>(g.points.size());
    const double hl = 0.5 * geo.length, hw = 0.5 * geo.width;
    const std::size_t cells_before = g.types.size();
    if (geo.square) {
      // Corner (ix, iy, iz) is point base + ix + 2 iy + 4 iz; every face is listed
      // counter-clockwise seen from outside.
      for (int iz = 0; iz < 2; ++iz)
        for (int iy = 0; iy < 2; ++iy)
          for (int ix = 0; ix < 2; ++ix)
            g.points.push_back(geo.center + Vec3{ix ? hl : -hl, iy ? hw : -hw, iz ? hw : -hw});
      auto c = [base](int ix, int iy, int iz) { return base + ix + 2 * iy + 4 * iz; };
      g.add_cell(kVtkQuad, {c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0)});  // x-
      g.add_cell(kVtkQuad, {c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1)});  // x+
      g.add_cell(kVtkQuad, {c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1)});  // y-
      g.add_cell(kVtkQuad, {c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0)});  // y+
      g.add_cell(kVtkQuad, {c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0)});  // z-
      g.add_cell(kVtkQuad, {c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1)});  // z+
    } else {
      // Ring at x- (points base + k), ring at x+ (base + N + k), angle measured from +y to +z.
      constexpr int n = kCylinderSides;
      for (int end = 0; end < 2; ++end)
        for (int k = 0; k < n; ++k) {
          const double a = 2.0 * std::numbers::pi * k / n;
          g.points.push_back(geo.center + Vec3{end ? hl : -hl, hw * std::cos(a), hw * std::sin(a)});
        }
      for (int k = 0; k < n; ++k) {
        const std::int64_t k1 = (k + 1) % n;
        g.add_cell(kVtkQuad, {base + k, base + k1, base + n + k1, base + n + k});
      }
      // End caps: reversed at x- so that it faces -x, in ring order at x+.
      for (int k = 0; k < n; ++k) g.connectivity.push_back(base + (n - k) % n);
      g.offsets.push_back(static_cast<std::int64_t>(g.connectivity.size()));
      g.types.push_back(kVtkPolygon);
      for (int k = 0; k < n; ++k) g.connectivity.push_back(base + n + k);
      g.offsets.push_back(static_cast<std::int64_t>(g.connectivity.size()));
      g.types.push_back(kVtkPolygon);
    }
    rod.resize(rod.size() + (g.types.size() - cells_before), static_cast<std::int32_t>(r));
  }
  g.cell_data.push_back(make_array("rod", rod));
  write_grid(path, s.time, g);
}

void write_surfaces_vtu(const std::string& path, double time, const SurfaceTriangles& surfaces,
                        const std::vector<std::int32_t>& body_of_triangle) {
  Grid g;
  g.points = surfaces.points;
  for (const auto& t : surfaces.triangles)
    g.add_cell(kVtkTriangle, {static_cast<std::int64_t>(t[0]), static_cast<std::int64_t>(t[1]),
                              static_cast<std::int64_t>(t[2])});
  g.cell_data.push_back(make_array("body", body_of_triangle));
  write_grid(path, time, g);
}

void write_pvd(const std::string& path,
               const std::vector<std::pair<double, std::string>>& entries) {
  std::string xml =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <Collection>\n";
  for (const auto& [t, file] : entries)
    xml += "    <DataSet timestep=\"" + format_double(t) + "\" group=\"\" part=\"0\" file=\"" +
           xml_escape(file) + "\"/>\n";
  xml += "  </Collection>\n</VTKFile>\n";
  write_atomically(
      path, [&](std::ostream& o) { o << xml; }, true);
}

}  // namespace intrude
