#include "io/vtk.hpp"

#include <cstdint>
#include <cstring>

#include <fmt/format.h>

#include "io/atomic_file.hpp"

namespace tribo {
namespace {

// VTK's "binary" inline format: base64 of a UInt64 byte count followed by the data.
std::string base64(const std::vector<unsigned char> &bytes) {
  static const char *tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    out += tbl[(v >> 18) & 63]; out += tbl[(v >> 12) & 63]; out += tbl[(v >> 6) & 63]; out += tbl[v & 63];
  }
  if (i < bytes.size()) {
    unsigned v = bytes[i] << 16;
    if (i + 1 < bytes.size()) v |= bytes[i + 1] << 8;
    out += tbl[(v >> 18) & 63];
    out += tbl[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? tbl[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

template <typename T>
std::string encode(const std::vector<T> &values) {
  const std::uint64_t nbytes = values.size() * sizeof(T);
  std::vector<unsigned char> bytes(sizeof(nbytes) + nbytes);
  std::memcpy(bytes.data(), &nbytes, sizeof(nbytes));
  if (nbytes) std::memcpy(bytes.data() + sizeof(nbytes), values.data(), nbytes);
  return base64(bytes);
}

template <typename T>
void data_array(std::string &out, const char *type, const char *name, int components, const std::vector<T> &v) {
  fmt::format_to(std::back_inserter(out),
                 "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">\n{}\n"
                 "        </DataArray>\n",
                 type, name, components, encode(v));
}

// A String array in ASCII, as VTK's own writer puts it: each string's bytes as
// numbers, each string ended by a 0.
void string_array(std::string &out, const char *name, const std::vector<std::string> &v) {
  fmt::format_to(std::back_inserter(out),
                 "        <DataArray type=\"String\" Name=\"{}\" NumberOfTuples=\"{}\" format=\"ascii\">\n         ", name,
                 v.size());
  for (const auto &text : v) {
    for (char c : text) fmt::format_to(std::back_inserter(out), " {}", static_cast<int>(static_cast<unsigned char>(c)));
    out += " 0";
  }
  out += "\n        </DataArray>\n";
}

std::vector<double> flatten(const std::vector<Vec3> &v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const auto &a : v) { out.push_back(a.x); out.push_back(a.y); out.push_back(a.z); }
  return out;
}

const char *kHeader =
    "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
    "header_type=\"UInt64\">\n  <PolyData>\n";

}  // namespace

std::string particles_vtp(const Particles &p, const std::vector<std::string> &species_names) {
  const std::size_t n = p.size();
  std::string out = kHeader;
  // the names that the point array "species" numbers, from 0
  out += "    <FieldData>\n";
  string_array(out, "species_names", species_names);
  out += "    </FieldData>\n";
  fmt::format_to(std::back_inserter(out),
                 "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"0\">\n      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n", n, n);
  data_array(out, "Float64", "radius", 1, p.radius);
  data_array(out, "Float64", "velocity", 3, flatten(p.v));
  data_array(out, "Float64", "angular_velocity", 3, flatten(p.w));
  data_array(out, "Int32", "species", 1, p.species);
  data_array(out, "Float64", "charge", 1, p.charge);
  std::vector<double> q_over_m(n);
  for (std::size_t i = 0; i < n; ++i) q_over_m[i] = p.mass[i] > 0 ? p.charge[i] / p.mass[i] : 0.0;
  data_array(out, "Float64", "charge_to_mass_C_per_kg", 1, q_over_m);
  if (p.f.size() == n) data_array(out, "Float64", "force", 3, flatten(p.f));  // N, all it feels
  if (p.efield.size() == n) data_array(out, "Float64", "field", 3, flatten(p.efield));  // V/m at the centre
  data_array(out, "Int64", "id", 1, p.label);  // (the file's own id for a bed read from one)
  out += "      </PointData>\n      <Points>\n";
  data_array(out, "Float64", "Points", 3, flatten(p.x));
  out += "      </Points>\n      <Verts>\n";
  std::vector<std::int64_t> conn(n), offs(n);
  for (std::size_t i = 0; i < n; ++i) { conn[i] = static_cast<std::int64_t>(i); offs[i] = static_cast<std::int64_t>(i + 1); }
  data_array(out, "Int64", "connectivity", 1, conn);
  data_array(out, "Int64", "offsets", 1, offs);
  out += "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return out;
}

std::string walls_vtp(const std::vector<Wall> &walls, const std::vector<Vec3> &points, Vec3 box_lo, Vec3 box_size,
                      double extent, const std::vector<double> &charges) {
  std::vector<Vec3> corners;
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const Vec3 n = walls[w].normal;
    // two tangent directions
    const Vec3 helper = std::fabs(n.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
    Vec3 t1 = cross(n, helper);
    t1 *= 1.0 / norm(t1);
    const Vec3 t2 = cross(n, t1);
    Vec3 centre = points[w];
    double h1 = 0.5 * extent, h2 = 0.5 * extent;
    if (walls[w].container_face) {
      // centre of the face, spanning the box
      const Vec3 shift = points[w] - walls[w].point;
      centre = box_lo + 0.5 * box_size + shift;
      for (int k = 0; k < 3; ++k)
        if (n[k] != 0) centre[k] = points[w][k];
      h1 = 0.5 * std::fabs(dot(t1, box_size));
      h2 = 0.5 * std::fabs(dot(t2, box_size));
    }
    corners.push_back(centre - h1 * t1 - h2 * t2);
    corners.push_back(centre + h1 * t1 - h2 * t2);
    corners.push_back(centre + h1 * t1 + h2 * t2);
    corners.push_back(centre - h1 * t1 + h2 * t2);
  }
  const std::size_t nw = walls.size();
  std::string out = kHeader;
  fmt::format_to(std::back_inserter(out),
                 "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"{}\">\n      <CellData Scalars=\"wall\">\n", 4 * nw, nw);
  std::vector<std::int32_t> index(nw);
  for (std::size_t w = 0; w < nw; ++w) index[w] = static_cast<std::int32_t>(w);
  data_array(out, "Int32", "wall", 1, index);
  std::vector<std::string> names(nw);
  for (std::size_t w = 0; w < nw; ++w) names[w] = walls[w].name;
  string_array(out, "name", names);
  data_array(out, "Float64", "charge", 1, charges);  // C, taken from the particles so far
  out += "      </CellData>\n      <Points>\n";
  data_array(out, "Float64", "Points", 3, flatten(corners));
  out += "      </Points>\n      <Polys>\n";
  std::vector<std::int64_t> conn(4 * nw), offs(nw);
  for (std::size_t k = 0; k < 4 * nw; ++k) conn[k] = static_cast<std::int64_t>(k);
  for (std::size_t w = 0; w < nw; ++w) offs[w] = static_cast<std::int64_t>(4 * (w + 1));
  data_array(out, "Int64", "connectivity", 1, conn);
  data_array(out, "Int64", "offsets", 1, offs);
  out += "      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return out;
}

std::string grid_vti(const GridView &g, const std::function<Vec3(const Vec3 &)> &external_field) {
  const int nx = g.n[0], ny = g.n[1], nz = g.n[2];
  const std::size_t total = static_cast<std::size_t>(nx) * ny * nz;
  auto at = [&](int a, int b, int c) {
    if (g.reversed[0]) a = nx - 1 - a;
    if (g.reversed[1]) b = ny - 1 - b;
    if (g.reversed[2]) c = nz - 1 - c;
    return g.potential[(static_cast<std::size_t>(c) * ny + b) * nx + a];
  };
  std::vector<double> phi, field, external;
  phi.reserve(total);
  field.reserve(3 * total);
  external.reserve(3 * total);
  for (int c = 0; c < nz; ++c)
    for (int b = 0; b < ny; ++b)
      for (int a = 0; a < nx; ++a) {
        // one-sided at the grid's edges, central inside
        auto diff = [&](int k) {
          int lo[3] = {a, b, c}, hi[3] = {a, b, c};
          if (lo[k] > 0) --lo[k];
          if (hi[k] < g.n[k] - 1) ++hi[k];
          const double span = (hi[k] - lo[k]) * g.spacing[k];
          return span > 0 ? -(at(hi[0], hi[1], hi[2]) - at(lo[0], lo[1], lo[2])) / span : 0.0;
        };
        phi.push_back(at(a, b, c));
        const Vec3 ext = external_field(g.origin + Vec3{a * g.spacing[0], b * g.spacing[1], c * g.spacing[2]});
        for (int k = 0; k < 3; ++k) field.push_back(diff(k) + ext[k]);
        for (int k = 0; k < 3; ++k) external.push_back(ext[k]);
      }
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
                    "header_type=\"UInt64\">\n";
  fmt::format_to(std::back_inserter(out),
                 "  <ImageData WholeExtent=\"0 {} 0 {} 0 {}\" Origin=\"{:.17g} {:.17g} {:.17g}\" Spacing=\"{:.17g} {:.17g} {:.17g}\">\n"
                 "    <Piece Extent=\"0 {} 0 {} 0 {}\">\n      <PointData Scalars=\"potential\" Vectors=\"field\">\n",
                 nx - 1, ny - 1, nz - 1, g.origin.x, g.origin.y, g.origin.z, g.spacing[0], g.spacing[1], g.spacing[2],
                 nx - 1, ny - 1, nz - 1);
  data_array(out, "Float64", "potential", 1, phi);
  data_array(out, "Float64", "field", 3, field);
  data_array(out, "Float64", "external_field", 3, external);
  out += "      </PointData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return out;
}

void PvdCollection::add(double time, const std::string &relative_file) {
  entries_.emplace_back(time, relative_file);
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto &[t, f] : entries_)
    fmt::format_to(std::back_inserter(out), "    <DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", t, f);
  out += "  </Collection>\n</VTKFile>\n";
  write_file_atomically(file_, out);
}

}  // namespace tribo
