// Reading and writing `[[intruders]]` tables (body_spec.hpp).
#include "intrude/io/body_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "intrude/io/toml_reader.hpp"

namespace intrude {

namespace {

using nlohmann::json;

constexpr const char* kShapeWords[] = {"box", "cylinder", "sphere", "cone", "plate", "mesh"};
constexpr const char* kMotionWords[] = {"prescribed", "table", "servo", "free"};

struct BodyKey {
  const char* key;
  const char* applies;  // shapes, or "all"
  const char* unit;
  const char* help;
};

// The keys, for the docs and for the message that lists what a shape takes.
constexpr BodyKey kBodyKeys[] = {
    {"name", "all", "",
     "names bodies/NAME.csv; letters, digits, - and _; default body0, body1, ..."},
    {"shape", "all", "", "\"box\", \"cylinder\", \"sphere\", \"cone\", \"plate\" or \"mesh\""},
    {"size", "box, plate", "m", "box: edges [x, y, z]; plate: edges [x, y] (normal along z)"},
    {"thickness", "plate", "m", "plate thickness (default 1e-3)"},
    {"radius", "cylinder, sphere, cone", "m", "radius (cone: of the base)"},
    {"length", "cylinder", "m", "length along the axis, flat end caps"},
    {"height", "cone", "m", "from the base to the tip"},
    {"axis", "cylinder, cone", "", "direction of the axis (cone: base to tip); default [1, 0, 0]"},
    {"mesh", "mesh", "", "STL (binary or ASCII) or OBJ file; relative to the config's folder"},
    {"scale", "mesh", "", "factor from the file's units to metres (default 1)"},
    {"orientation", "all", "[-, -, -, deg]",
     "axis and angle [ax, ay, az, degrees] turning the body about its reference point"},
    {"position", "all", "m",
     "[x, y, h]: the reference point's x and y, and the height h of the body's lowest point "
     "above the highest grain beneath it, as the paper's rods start (default: the container's "
     "centre, h = 0.5e-3)"},
    {"velocity", "all", "m/s", "constant velocity of the reference point (default 0)"},
    {"angular_velocity", "all", "rad/s", "constant angular velocity about the reference point"},
    {"segments", "all", "",
     "[[intruders.segments]] in order, each: duration (s; 0 in the last: for ever), velocity, "
     "angular_velocity, pivot ([x, y, h] as position: h above the free surface; the point the "
     "turn is about at the segment's start, travelling with velocity; default the reference)"},
    {"motion", "all", "",
     "\"prescribed\" (velocity, angular_velocity or segments; default), \"table\", \"servo\" or "
     "\"free\""},
    {"table", "table", "",
     "CSV with a header t, x, y, z [, rx, ry, rz | qw, qx, qy, qz]: displacement of the reference "
     "point (m) and turn (rotation vector in rad, or quaternion) from the placed pose against "
     "time (s since the start of the intrusion), linear and slerp between rows"},
    {"servo_axis", "servo", "", "the direction the body presses in (default [0, 0, -1])"},
    {"servo_force", "servo", "N", "target force on the grains along servo_axis (required)"},
    {"servo_max_speed", "servo", "m/s",
     "cap of the speed along the axis (required; at most skin / (2 dt))"},
    {"servo_gain", "servo", "",
     "proportional gain: speed = v_max (gain e + ki integral e dt), "
     "e = (F - push) / F (default 1)"},
    {"servo_integral_gain", "servo", "1/s", "integral gain ki (default 0)"},
    {"density", "free", "kg/m^3", "of a uniform solid body (or give mass)"},
    {"mass", "free", "kg", "of the body, uniform (or give density)"},
    {"inertia", "free", "kg m^2",
     "[Ixx, Iyy, Izz, Ixy, Ixz, Iyz] about the centre of mass, body frame (default: from the "
     "shape and mass)"},
    {"translation_axis", "free", "", "moves only along this direction (default: free)"},
    {"fixed_orientation", "free", "", "true: the body does not turn (default false)"},
    {"depth", "all", "m", "the run ends when the lowest point is this far below the surface"},
    {"youngs_modulus", "all", "Pa", "of the body (default 5e6)"},
    {"poisson_ratio", "all", "", "of the body (default 0.3)"},
    {"restitution", "all", "", "with the grains (default 0.2)"},
    {"friction", "all", "", "with the grains (default 0.5)"},
};

bool is_motion_key(const BodyKey& k) {
  const std::string a = k.applies;
  return a == "table" || a == "servo" || a == "free";
}

bool applies(const BodyKey& k, BodyShape shape) {
  const std::string a = k.applies;
  return a == "all" || is_motion_key(k) ||
         a.find(kShapeWords[static_cast<int>(shape)]) != std::string::npos;
}

bool applies(const BodyKey& k, BodyMotion motion) {
  return !is_motion_key(k) || std::string(k.applies) == kMotionWords[static_cast<int>(motion)];
}

std::string keys_of(BodyShape shape) {
  std::string s;
  for (const BodyKey& k : kBodyKeys)
    if (applies(k, shape)) s += (s.empty() ? "" : ", ") + std::string(k.key);
  return s;
}

template <std::size_t N>
bool read_array(Reader& r, const std::string& key, std::array<double, N>& out, bool positive) {
  const toml::node* n = r.get(key);
  if (!n) return false;
  const toml::array* a = n->as_array();
  const std::string rule =
      fmt::format("must be an array of {} finite numbers{}", N, positive ? " > 0" : "");
  if (!a || a->size() != N) fail(r.name(key), describe(*n), rule);
  for (std::size_t i = 0; i < N; ++i) {
    const toml::node& e = (*a)[i];
    const double v = e.is_number() ? e.value<double>().value() : NAN;
    if (!std::isfinite(v) || (positive && v <= 0.0)) fail(r.name(key), describe(*n), rule);
    out[i] = v;
  }
  return true;
}

void read_positive(Reader& r, const std::string& key, double& out) {
  r.number(
      key, out, [](double v) { return std::isfinite(v) && v > 0.0; }, "must be a number > 0");
}

void read_material(Reader& r, SurfaceMaterialSpec& m) {
  read_positive(r, "youngs_modulus", m.youngs_modulus);
  r.number(
      "poisson_ratio", m.poisson_ratio, [](double x) { return x > -1.0 && x < 0.5; },
      "must be in (-1, 0.5)");
  r.number(
      "restitution", m.restitution, [](double x) { return x > 0.0 && x <= 1.0; },
      "must be in (0, 1]");
  r.number(
      "friction", m.friction, [](double x) { return std::isfinite(x) && x >= 0.0; },
      "must be a number >= 0");
}

void read_segments(Reader& r, const toml::node* n, BodySpec& b) {
  if (!n->is_array_of_tables())
    fail(r.name("segments"), describe(*n), "must be an array of tables ([[intruders.segments]])");
  const toml::array& a = *n->as_array();
  for (std::size_t s = 0; s < a.size(); ++s) {
    Reader sr(*a[s].as_table(), fmt::format("{}[{}]", r.name("segments"), s));
    SegmentSpec seg;
    sr.number(
        "duration", seg.duration, [](double v) { return std::isfinite(v) && v >= 0.0; },
        "must be a number >= 0 (s)");
    if (seg.duration == 0.0 && s + 1 < a.size())
      fail(sr.name("duration"), sr.has("duration") ? "0" : "missing",
           "must be > 0 (s): only the last segment may last for ever");
    read_array(sr, "velocity", seg.velocity, false);
    read_array(sr, "angular_velocity", seg.angular_velocity, false);
    seg.has_pivot = read_array(sr, "pivot", seg.pivot, false);
    sr.reject_unknown();
    b.segments.push_back(seg);
  }
  if (a.empty()) fail(r.name("segments"), "[]", "must hold at least one segment");
}

std::string relative_to(const std::string& path, const std::string& base_dir) {
  std::filesystem::path p(path);
  if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
  return p.lexically_normal().string();
}

void read_motion(Reader& r, const toml::table& t, BodySpec& b, const std::string& base_dir) {
  std::string motion = "prescribed";
  r.string("motion", motion);
  const auto* word = std::find(std::begin(kMotionWords), std::end(kMotionWords), motion);
  if (word == std::end(kMotionWords))
    fail(r.name("motion"), "\"" + motion + "\"",
         "must be \"prescribed\", \"table\", \"servo\" or \"free\"");
  b.motion = static_cast<BodyMotion>(word - std::begin(kMotionWords));
  for (const BodyKey& k : kBodyKeys)
    if (!applies(k, b.motion) && t.contains(k.key))
      fail(r.name(k.key), describe(*t.get(k.key)),
           fmt::format("is a key of motion = \"{}\", not of \"{}\"", k.applies, motion));
  const bool moving =
      t.contains("velocity") || t.contains("angular_velocity") || t.contains("segments");
  const auto nonzero_axis = [&](const char* key, std::array<double, 3>& axis, bool required) {
    if (read_array(r, key, axis, false) || required)
      if (axis == std::array<double, 3>{})
        fail(r.name(key), "[0, 0, 0]", "must be a non-zero direction");
  };
  switch (b.motion) {
    case BodyMotion::kPrescribed:
      break;
    case BodyMotion::kTable: {
      if (moving)
        fail(r.name("motion"), "\"table\"",
             "moves the body by its table: velocity, angular_velocity and segments do not apply");
      r.string("table", b.table);
      if (b.table.empty()) fail(r.name("table"), "missing", "is required: a CSV file");
      b.table = relative_to(b.table, base_dir);
      break;
    }
    case BodyMotion::kServo:
      if (moving)
        fail(r.name("motion"), "\"servo\"",
             "moves the body by its force: velocity, angular_velocity and segments do not apply");
      nonzero_axis("servo_axis", b.servo_axis, true);
      read_positive(r, "servo_force", b.servo_force);
      if (b.servo_force <= 0.0) fail(r.name("servo_force"), "missing", "is required (N, > 0)");
      read_positive(r, "servo_max_speed", b.servo_max_speed);
      if (b.servo_max_speed <= 0.0)
        fail(r.name("servo_max_speed"), "missing",
             "is required: a servo needs a cap on its speed (m/s, > 0)");
      r.number(
          "servo_gain", b.servo_gain, [](double v) { return std::isfinite(v) && v > 0.0; },
          "must be a number > 0");
      r.number(
          "servo_integral_gain", b.servo_integral_gain,
          [](double v) { return std::isfinite(v) && v >= 0.0; }, "must be a number >= 0 (1/s)");
      break;
    case BodyMotion::kFree: {
      if (t.contains("segments"))
        fail(r.name("segments"), "given",
             "do not apply to a free body (velocity and "
             "angular_velocity are its initial values)");
      read_positive(r, "density", b.density);
      read_positive(r, "mass", b.mass);
      if ((b.density > 0.0) == (b.mass > 0.0))
        fail(r.name("mass"), b.mass > 0.0 ? fmt::format("{}", b.mass) : "missing",
             "a free body needs its density (kg/m^3) or its mass (kg), one of the two");
      if (read_array(r, "inertia", b.inertia, false) && b.inertia != std::array<double, 6>{} &&
          !(b.inertia[0] > 0.0 && b.inertia[1] > 0.0 && b.inertia[2] > 0.0))
        fail(r.name("inertia"), describe(*t.get("inertia")),
             "must be [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] with Ixx, Iyy, Izz > 0 (kg m^2)");
      if (t.contains("translation_axis"))
        nonzero_axis("translation_axis", b.translation_axis, true);
      r.boolean("fixed_orientation", b.fixed_orientation);
      break;
    }
  }
}

BodySpec read_body(const toml::table& t, std::size_t index, const std::string& base_dir,
                   const ContainerSpec& container) {
  Reader r(t, fmt::format("intruders[{}]", index));
  BodySpec b;
  b.name = fmt::format("body{}", index);
  r.string("name", b.name);
  if (b.name.empty() || !std::all_of(b.name.begin(), b.name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
      }))
    fail(r.name("name"), "\"" + b.name + "\"",
         "must be a non-empty name of letters, digits, - and _ (it names bodies/NAME.csv)");
  std::string shape;
  r.string("shape", shape);
  const auto* word = std::find(std::begin(kShapeWords), std::end(kShapeWords), shape);
  if (word == std::end(kShapeWords))
    fail(r.name("shape"), shape.empty() ? "missing" : "\"" + shape + "\"",
         "must be \"box\", \"cylinder\", \"sphere\", \"cone\", \"plate\" or \"mesh\"");
  b.shape = static_cast<BodyShape>(word - std::begin(kShapeWords));
  // Keys of other shapes are errors that say what this shape takes.
  for (const BodyKey& k : kBodyKeys)
    if (!applies(k, b.shape) && t.contains(k.key))
      fail(r.name(k.key), describe(*t.get(k.key)),
           fmt::format("is not a key of a {}; its keys are {}", shape, keys_of(b.shape)));
  switch (b.shape) {
    case BodyShape::kBox:
      read_array(r, "size", b.size, true);
      break;
    case BodyShape::kPlate: {
      std::array<double, 2> edges{b.size[0], b.size[1]};
      read_array(r, "size", edges, true);
      b.size = {edges[0], edges[1], 0.0};
      read_positive(r, "thickness", b.thickness);
      b.size[2] = b.thickness;
      break;
    }
    case BodyShape::kCylinder:
      read_positive(r, "radius", b.radius);
      read_positive(r, "length", b.length);
      break;
    case BodyShape::kSphere:
      read_positive(r, "radius", b.radius);
      break;
    case BodyShape::kCone:
      read_positive(r, "radius", b.radius);
      read_positive(r, "height", b.height);
      break;
    case BodyShape::kMesh: {
      r.string("mesh", b.mesh);
      if (b.mesh.empty()) fail(r.name("mesh"), "missing", "is required: an STL or OBJ file");
      b.mesh = relative_to(b.mesh, base_dir);
      read_positive(r, "scale", b.scale);
      break;
    }
  }
  if (b.shape == BodyShape::kCylinder || b.shape == BodyShape::kCone) {
    read_array(r, "axis", b.axis, false);
    if (b.axis == std::array<double, 3>{})
      fail(r.name("axis"), "[0, 0, 0]", "must be a non-zero direction");
  }
  if (read_array(r, "orientation", b.orientation, false) && b.orientation[0] == 0.0 &&
      b.orientation[1] == 0.0 && b.orientation[2] == 0.0 && b.orientation[3] != 0.0)
    fail(r.name("orientation"), describe(*t.get("orientation")),
         "must be [ax, ay, az, degrees] with a non-zero axis");
  b.position = {0.5 * container.size_x, 0.5 * container.size_y, b.position[2]};
  read_array(r, "position", b.position, false);
  read_array(r, "velocity", b.velocity, false);
  read_array(r, "angular_velocity", b.angular_velocity, false);
  if (const toml::node* s = r.get("segments")) {
    if (t.contains("velocity") || t.contains("angular_velocity"))
      fail(r.name("segments"), "given with velocity/angular_velocity",
           "give either segments or a constant velocity and angular_velocity, not both");
    read_segments(r, s, b);
  }
  read_motion(r, t, b, base_dir);
  r.number(
      "depth", b.depth, [](double v) { return std::isfinite(v) && v >= 0.0; },
      "must be a number >= 0 (m below the free surface; 0: none)");
  read_material(r, b.material);
  r.reject_unknown();
  return b;
}

json arr(const auto& a) { return json(std::vector<double>(a.begin(), a.end())); }

}  // namespace

std::vector<BodySpec> read_body_specs(const toml::array& intruders, const std::string& base_dir,
                                      const ContainerSpec& container) {
  if (!intruders.is_array_of_tables() || intruders.empty())
    fail("intruders", describe(intruders),
         "must be the table [intruders] (the paper's two rods) or one or more [[intruders]] "
         "tables");
  std::vector<BodySpec> bodies;
  std::set<std::string> names;
  for (std::size_t i = 0; i < intruders.size(); ++i) {
    bodies.push_back(read_body(*intruders[i].as_table(), i, base_dir, container));
    if (!names.insert(bodies.back().name).second)
      fail(fmt::format("intruders[{}].name", i), "\"" + bodies.back().name + "\"",
           "must be unique: another body has that name");
  }
  return bodies;
}

json body_spec_to_json(const BodySpec& b) {
  json j;
  j["name"] = b.name;
  j["shape"] = kShapeWords[static_cast<int>(b.shape)];
  switch (b.shape) {
    case BodyShape::kBox:
      j["size"] = arr(b.size);
      break;
    case BodyShape::kPlate:
      j["size"] = json::array({b.size[0], b.size[1]});
      j["thickness"] = b.thickness;
      break;
    case BodyShape::kCylinder:
      j["radius"] = b.radius;
      j["length"] = b.length;
      j["axis"] = arr(b.axis);
      break;
    case BodyShape::kSphere:
      j["radius"] = b.radius;
      break;
    case BodyShape::kCone:
      j["radius"] = b.radius;
      j["height"] = b.height;
      j["axis"] = arr(b.axis);
      break;
    case BodyShape::kMesh:
      j["mesh"] = b.mesh;
      j["scale"] = b.scale;
      break;
  }
  j["orientation"] = arr(b.orientation);
  j["position"] = arr(b.position);
  j["motion"] = kMotionWords[static_cast<int>(b.motion)];
  switch (b.motion) {
    case BodyMotion::kPrescribed:
    case BodyMotion::kFree:
      break;
    case BodyMotion::kTable:
      j["table"] = b.table;
      break;
    case BodyMotion::kServo:
      j["servo_axis"] = arr(b.servo_axis);
      j["servo_force"] = b.servo_force;
      j["servo_max_speed"] = b.servo_max_speed;
      j["servo_gain"] = b.servo_gain;
      j["servo_integral_gain"] = b.servo_integral_gain;
      break;
  }
  if (b.motion == BodyMotion::kFree) {
    if (b.density > 0.0) j["density"] = b.density;
    if (b.mass > 0.0) j["mass"] = b.mass;
    j["inertia"] = arr(b.inertia);
    j["translation_axis"] = arr(b.translation_axis);
    j["fixed_orientation"] = b.fixed_orientation;
  }
  if (!b.segments.empty()) {
    json segs = json::array();
    for (const SegmentSpec& s : b.segments) {
      json e{{"duration", s.duration},
             {"velocity", arr(s.velocity)},
             {"angular_velocity", arr(s.angular_velocity)}};
      if (s.has_pivot) e["pivot"] = arr(s.pivot);
      segs.push_back(e);
    }
    j["segments"] = segs;
  } else if (b.motion == BodyMotion::kPrescribed || b.motion == BodyMotion::kFree) {
    j["velocity"] = arr(b.velocity);
    j["angular_velocity"] = arr(b.angular_velocity);
  }
  j["depth"] = b.depth;
  j["youngs_modulus"] = b.material.youngs_modulus;
  j["poisson_ratio"] = b.material.poisson_ratio;
  j["restitution"] = b.material.restitution;
  j["friction"] = b.material.friction;
  return j;
}

std::string body_keys_markdown() {
  std::string s = "| key | shapes | unit | meaning |\n|---|---|---|---|\n";
  for (const BodyKey& k : kBodyKeys)
    s += fmt::format("| `{}` | {} | {} | {} |\n", k.key, k.applies, k.unit, k.help);
  return s;
}

}  // namespace intrude
