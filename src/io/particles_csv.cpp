#include "io/particles_csv.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "particles/initial_state.hpp"
#include "particles/placement.hpp"
#include "scenario/input_file.hpp"

namespace tribo {

namespace {
// far past any bed a machine holds (some 300 bytes a row): the memory check stops it first
constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{1} << 40;
}  // namespace

std::string particles_csv(const Particles &p, const Scenario &sc, double time) {
  std::string out = "time_s,id,x,y,z,vx,vy,vz,wx,wy,wz,radius,species,charge\n";
  out.reserve(out.size() + p.size() * 200);
  for (std::size_t i = 0; i < p.size(); ++i) {
    fmt::format_to(std::back_inserter(out), "{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g}\n",
                   time, p.label[i], p.x[i].x, p.x[i].y, p.x[i].z, p.v[i].x, p.v[i].y, p.v[i].z, p.w[i].x, p.w[i].y,
                   p.w[i].z, p.radius[i], sc.species[static_cast<std::size_t>(p.species[i])].name, p.charge[i]);
  }
  return out;
}

namespace {

std::vector<std::string> split(const std::string &line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\r')) cell.pop_back();
    std::size_t b = 0;
    while (b < cell.size() && cell[b] == ' ') ++b;
    cells.push_back(cell.substr(b));
  }
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

// One line of at most kMaxLine characters (a bed file's rows are some 300), without its '\n'.
bool read_line(std::istream &in, std::string &line, const SourcePlace &where) {
  constexpr std::size_t kMaxLine = 65536;
  line.clear();
  auto *buf = in.rdbuf();
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) return !line.empty();
    if (c == '\n') return true;
    if (line.size() == kMaxLine) throw Error(fmt::format("a row longer than {} characters", kMaxLine), where);
    line += static_cast<char>(c);
  }
}

}  // namespace

Particles read_particles_csv(const Scenario &sc, const std::filesystem::path &file, const CsvReading &how) {
  std::ifstream in = open_input(file, kMaxCsvBytes, "the particles CSV", how.key);
  const std::string fname = file.string();
  std::string line;
  int row = 1;
  if (!read_line(in, line, SourcePlace{fname, row, 0})) throw Error("the particles CSV is empty", SourcePlace{fname, 1, 0});
  const auto header = split(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t k = 0; k < header.size(); ++k)
    if (!col.emplace(header[k], k).second)
      throw Error(fmt::format("column '{}' appears twice in the header", brief(header[k])), SourcePlace{fname, 1, 0});
  static const char *kRequired[] = {"id", "x", "y", "z", "vx", "vy", "vz", "radius", "species"};
  for (const char *name : kRequired)
    if (!col.count(name))
      throw Error(fmt::format("the header lacks column '{}' (wants [time_s,]id,x,y,z,vx,vy,vz[,wx,wy,wz],radius,species[,charge]; others are ignored)", name),
                  SourcePlace{fname, 1, 0});
  if (how.charge_required && !col.count("charge"))
    throw Error(fmt::format("the header lacks column 'charge': {} feeds charged grains (a run's particles/*.csv has it)",
                            how.key),
                SourcePlace{fname, 1, 0});
  Particles p;
  std::vector<std::pair<std::int64_t, int>> seen;  // (id, row): checked once all are read
  std::vector<int> rows;  // each particle's, for the messages of the initial state
  while (read_line(in, line, SourcePlace{fname, row + 1, 0})) {
    ++row;
    if (row % 65536 == 0) check_memory(row, SourcePlace{fname, row, 0});
    if (line.empty() || line == "\r") continue;
    const auto cells = split(line);
    const SourcePlace where{fname, row, 0};
    if (cells.size() != header.size())
      throw Error(fmt::format("row has {} values, the header {}", cells.size(), header.size()), where);
    auto number = [&](const char *name, double fallback, bool needed) {
      auto it = col.find(name);
      if (it == col.end()) {
        if (needed) throw Error(fmt::format("missing column '{}'", name), where);
        return fallback;
      }
      const std::string &s = cells[it->second];
      double v = 0;
      auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v))
        throw Error(fmt::format("column '{}' wants a finite number, got \"{}\"", name, brief(s)), where);
      return v;
    };
    const double id = number("id", 0, true);
    if (id != std::floor(id) || std::fabs(id) > 9e15) throw Error("column 'id' wants an integer", where);
    const std::string &sp_text = cells[col["species"]];
    int sp = -1;
    for (std::size_t s = 0; s < sc.species.size(); ++s)
      if (sc.species[s].name == sp_text) sp = static_cast<int>(s);
    if (sp < 0) {
      int idx = -1;
      auto [ptr, ec] = std::from_chars(sp_text.data(), sp_text.data() + sp_text.size(), idx);
      if (ec == std::errc() && ptr == sp_text.data() + sp_text.size() && idx >= 0 &&
          idx < static_cast<int>(sc.species.size()))
        sp = idx;
    }
    if (sp < 0) throw Error(fmt::format("unknown species \"{}\" (a name or an index from 0 to {})", brief(sp_text), sc.species.size() - 1), where);
    const double r = number("radius", 0, true);
    if (!(r > 0) || r > 1) throw Error(fmt::format("radius must lie in (0, 1] m, got {:g}", r), where);
    const auto pid = static_cast<std::int64_t>(id);
    seen.emplace_back(pid, row);
    rows.push_back(row);
    const auto &spec = sc.species[static_cast<std::size_t>(sp)];
    const Vec3 x{number("x", 0, true), number("y", 0, true), number("z", 0, true)};
    const Vec3 v{number("vx", 0, true), number("vy", 0, true), number("vz", 0, true)};
    const double q = number("charge", spec.initial_charge, false);
    p.add(pid, sp, spec.material, x, v, r, sc.materials[static_cast<std::size_t>(spec.material)].density, q);
    p.w.back() = Vec3{number("wx", 0, false), number("wy", 0, false), number("wz", 0, false)};
  }
  if (p.size() == 0) throw Error("the particles CSV has no rows", SourcePlace{fname});
  std::sort(seen.begin(), seen.end());
  for (std::size_t k = 1; k < seen.size(); ++k)
    if (seen[k].first == seen[k - 1].first)
      throw Error(fmt::format("id {} appears again (first on row {})", seen[k].first, seen[k - 1].second),
                  SourcePlace{fname, seen[k].second, 0});
  if (how.bed) check_initial_state(sc, p, ParticleSource{file, std::move(rows)});
  return p;
}

}  // namespace tribo
