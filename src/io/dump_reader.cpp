// LAMMPS / LIGGGHTS text outputs (include/segmix/io/dump_reader.hpp).
#include "segmix/io/dump_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <iterator>
#include <limits>
#include <sstream>

#include "segmix/config/input_error.hpp"

namespace segmix::io {

namespace {

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t j = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > j) out.push_back(s.substr(j, i - j));
  }
  return out;
}

template <class T>
bool parse_number(std::string_view tok, T& value) {
  const char* end = tok.data() + tok.size();
  const auto [ptr, ec] = std::from_chars(tok.data(), end, value);
  return ec == std::errc() && ptr == end;
}

std::string where(const std::filesystem::path& file, std::int64_t line) {
  return fmt::format("{}:{}", file.string(), line);
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& t : v) {
    if (!s.empty()) s += ' ';
    s += t;
  }
  return s;
}

/// Column roles of an ATOMS line.
enum Column : int { Id, Type, Radius, Diameter, X, Y, Z, Vx, Vy, Vz, Ix, Iy, Iz, Other };

Column role_of(std::string_view name) {
  static const std::pair<std::string_view, Column> table[] = {
      {"id", Id}, {"type", Type}, {"radius", Radius}, {"diameter", Diameter},
      {"x", X},   {"y", Y},       {"z", Z},           {"xu", X},
      {"yu", Y},  {"zu", Z},      {"vx", Vx},         {"vy", Vy},
      {"vz", Vz}, {"ix", Ix},     {"iy", Iy},         {"iz", Iz}};
  for (const auto& [n, r] : table)
    if (n == name) return r;
  return Other;
}

}  // namespace

// ---- TypeMap ----

TypeMap TypeMap::parse(std::string_view text, const std::string& source) {
  TypeMap m;
  auto bad = [&](std::string_view item, const std::string& why) {
    throw config::InputError(source, "",
                             fmt::format("\"{}\": {} (expected TYPE=SPECIES or FIRST-LAST=SPECIES, "
                                         "SPECIES 0 or 1, comma-separated)",
                                         item, why));
  };
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string_view item = text.substr(pos, comma - pos);
    pos = comma + 1;
    if (item.empty()) {
      if (comma == text.size()) break;
      bad(item, "empty entry");
    }
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) bad(item, "no '='");
    const std::string_view lhs = item.substr(0, eq), rhs = item.substr(eq + 1);
    int species = -1, first = 0, last = 0;
    if (!parse_number(rhs, species) || (species != 0 && species != 1)) bad(item, "bad species");
    const std::size_t dash = lhs.find('-');
    if (dash == std::string_view::npos) {
      if (!parse_number(lhs, first)) bad(item, "bad type");
      last = first;
    } else if (!parse_number(lhs.substr(0, dash), first) ||
               !parse_number(lhs.substr(dash + 1), last)) {
      bad(item, "bad type range");
    }
    if (first < 1 || last < first) bad(item, "types are 1-based and FIRST <= LAST");
    for (int t = first; t <= last; ++t) {
      if (m.species(t) >= 0) bad(item, fmt::format("type {} given twice", t));
      m.set(t, species);
    }
  }
  if (m.species_.empty()) throw config::InputError(source, "", "the type map is empty");
  return m;
}

int TypeMap::species(int type) const {
  const auto it = species_.find(type);
  return it == species_.end() ? -1 : it->second;
}

std::string TypeMap::to_string() const {
  // consecutive types of one species as a range, the form parse() reads
  std::string s;
  for (auto it = species_.begin(); it != species_.end();) {
    auto last = it;
    for (auto nx = std::next(it);
         nx != species_.end() && nx->first == last->first + 1 && nx->second == it->second; ++nx)
      last = nx;
    if (!s.empty()) s += ',';
    s += last == it ? fmt::format("{}={}", it->first, it->second)
                    : fmt::format("{}-{}={}", it->first, last->first, it->second);
    it = std::next(last);
  }
  return s;
}

// ---- DumpReader ----

DumpReader::DumpReader(std::filesystem::path file, TypeMap types)
    : file_(std::move(file)), types_(std::move(types)), in_(file_) {
  if (!in_) throw config::InputError(file_.string(), "", "cannot open the dump file");
}

bool DumpReader::next_line(std::string& line) {
  if (!std::getline(in_, line)) return false;
  ++line_no_;
  return true;
}

void DumpReader::fail(const std::string& reason) const {
  throw config::InputError(where(file_, line_no_), "", reason);
}

bool DumpReader::next(DemFrame& f) {
  std::string line;
  // Skip blank lines between frames; end of file here is the regular end.
  do {
    if (!next_line(line)) {
      if (frames_ == 0) throw config::InputError(file_.string(), "", "no frame (empty file)");
      return false;
    }
  } while (split(line).empty());
  auto expect_item = [&](std::string_view item) {
    if (line.rfind(item, 0) != 0) fail(fmt::format("expected \"{}\", found \"{}\"", item, line));
  };
  auto require_line = [&](std::string_view what) {
    if (!next_line(line)) {
      ++line_no_;
      fail(fmt::format("truncated frame: the file ends before {}", what));
    }
  };
  expect_item("ITEM: TIMESTEP");
  frame_line_ = line_no_;
  require_line("the timestep");
  {
    const auto t = split(line);
    if (t.size() != 1 || !parse_number(t[0], f.step))
      fail(fmt::format("timestep \"{}\" is not an integer", line));
  }
  require_line("ITEM: NUMBER OF ATOMS");
  expect_item("ITEM: NUMBER OF ATOMS");
  require_line("the number of atoms");
  std::int64_t n = 0;
  {
    const auto t = split(line);
    if (t.size() != 1 || !parse_number(t[0], n) || n < 0)
      fail(fmt::format("number of atoms \"{}\" is not a non-negative integer", line));
  }
  require_line("ITEM: BOX BOUNDS");
  expect_item("ITEM: BOX BOUNDS");
  for (int k = 0; k < 3; ++k) {
    require_line("the box bounds");
    const auto t = split(line);
    // orthogonal boxes: "lo hi"; a triclinic box adds a tilt factor, which is refused
    if (t.size() != 2 || !parse_number(t[0], f.box[2 * k]) || !parse_number(t[1], f.box[2 * k + 1]))
      fail(fmt::format("box bounds \"{}\" are not two numbers (only orthogonal boxes are read)",
                       line));
  }
  require_line("ITEM: ATOMS");
  expect_item("ITEM: ATOMS");
  // copied: `line` is reused for the atom lines
  const auto name_views =
      split(std::string_view(line).substr(std::string_view("ITEM: ATOMS").size()));
  const std::vector<std::string> names(name_views.begin(), name_views.end());
  std::vector<Column> roles;
  std::array<int, Other> position;
  position.fill(-1);
  for (std::size_t k = 0; k < names.size(); ++k) {
    const Column r = role_of(names[k]);
    roles.push_back(r);
    if (r != Other) {
      if (position[r] >= 0) fail(fmt::format("column \"{}\" given twice", names[k]));
      position[r] = static_cast<int>(k);
    }
  }
  {
    std::vector<std::string> missing;
    for (const auto& [c, name] : {std::pair{Id, "id"},
                                  {Type, "type"},
                                  {X, "x"},
                                  {Y, "y"},
                                  {Z, "z"},
                                  {Vx, "vx"},
                                  {Vy, "vy"},
                                  {Vz, "vz"}})
      if (position[c] < 0) missing.push_back(name);
    if (position[Radius] < 0 && position[Diameter] < 0) missing.push_back("radius or diameter");
    const int images = (position[Ix] >= 0) + (position[Iy] >= 0) + (position[Iz] >= 0);
    if (images != 0 && images != 3) missing.push_back("all of ix iy iz (some are given)");
    if (!missing.empty()) {
      std::string m;
      for (const auto& s : missing) {
        if (!m.empty()) m += ", ";
        m += s;
      }
      fail(
          fmt::format("unknown column layout \"{}\": missing {} (needs id, type, radius or "
                      "diameter, x y z or xu yu zu, vx vy vz; ix iy iz optional)",
                      joined(names), m));
    }
  }
  const bool images = position[Ix] >= 0;
  const auto count = static_cast<std::size_t>(n);
  for (auto* v : {&f.radius, &f.x, &f.y, &f.z, &f.vx, &f.vy, &f.vz}) v->resize(count);
  f.id.resize(count);
  f.type.resize(count);
  f.species.resize(count);
  for (auto* v : {&f.ix, &f.iy, &f.iz}) v->resize(images ? count : 0);
  const double scale = position[Radius] >= 0 ? 1.0 : 0.5;
  const int size_col = position[Radius] >= 0 ? position[Radius] : position[Diameter];
  for (std::size_t i = 0; i < count; ++i) {
    if (!next_line(line)) {
      ++line_no_;
      fail(fmt::format("truncated frame: {} atoms announced at step {}, the file ends after {}", n,
                       f.step, i));
    }
    const auto tok = split(line);
    if (tok.size() != names.size())
      fail(fmt::format("expected {} columns ({}), found {}", names.size(), joined(names),
                       tok.size()));
    auto real = [&](int col) {
      double v = 0.0;
      if (!parse_number(tok[static_cast<std::size_t>(col)], v) || !std::isfinite(v))
        fail(fmt::format("column {}: \"{}\" is not a finite number",
                         names[static_cast<std::size_t>(col)], tok[static_cast<std::size_t>(col)]));
      return v;
    };
    auto integer = [&](int col) {
      std::int64_t v = 0;
      if (!parse_number(tok[static_cast<std::size_t>(col)], v))
        fail(fmt::format("column {}: \"{}\" is not an integer",
                         names[static_cast<std::size_t>(col)], tok[static_cast<std::size_t>(col)]));
      return v;
    };
    f.id[i] = integer(position[Id]);
    f.type[i] = static_cast<std::int32_t>(integer(position[Type]));
    const int sp = types_.species(f.type[i]);
    if (sp < 0)
      fail(fmt::format("atom type {} is not in the type map ({})", f.type[i], types_.to_string()));
    f.species[i] = sp;
    f.radius[i] = scale * real(size_col);
    f.x[i] = real(position[X]);
    f.y[i] = real(position[Y]);
    f.z[i] = real(position[Z]);
    f.vx[i] = real(position[Vx]);
    f.vy[i] = real(position[Vy]);
    f.vz[i] = real(position[Vz]);
    if (images) {
      f.ix[i] = static_cast<std::int32_t>(integer(position[Ix]));
      f.iy[i] = static_cast<std::int32_t>(integer(position[Iy]));
      f.iz[i] = static_cast<std::int32_t>(integer(position[Iz]));
    }
  }
  ++frames_;
  return true;
}

std::string DumpReader::frame_location() const { return where(file_, frame_line_); }

// ---- series and profiles ----

namespace {

std::string clean_name(std::string_view n) {
  for (const std::string_view p : {"v_", "c_", "f_"})
    if (n.rfind(p, 0) == 0) return std::string(n.substr(p.size()));
  if (n == "TimeStep" || n == "Timestep") return "step";
  return std::string(n);
}

std::vector<std::string> read_lines(const std::filesystem::path& file, const char* what) {
  std::ifstream in(file);
  if (!in) throw config::InputError(file.string(), "", fmt::format("cannot open the {}", what));
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(std::move(l));
  return lines;
}

double number_at(const std::filesystem::path& file, std::size_t line, std::string_view tok,
                 std::string_view column) {
  double v = 0.0;
  if (!parse_number(tok, v))
    throw config::InputError(where(file, static_cast<std::int64_t>(line)), "",
                             fmt::format("column {}: \"{}\" is not a number", column, tok));
  return v;
}

}  // namespace

const std::vector<double>* DemSeries::find(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return &columns[k];
  return nullptr;
}

DemSeries read_series(const std::filesystem::path& file) {
  const auto lines = read_lines(file, "series file");
  DemSeries s;
  s.source = file.string();
  std::vector<std::string_view> header;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const auto tok = split(lines[k]);
    if (tok.empty()) continue;
    if (tok[0].front() == '#') {
      if (!s.names.empty())
        throw config::InputError(where(file, static_cast<std::int64_t>(k + 1)), "",
                                 "a comment line after the data (two runs in one file?)");
      header = tok;
      continue;
    }
    if (s.names.empty()) {
      // the title: "# a b c" or "#a b c"
      std::vector<std::string_view> h = header;
      if (!h.empty() && h[0] == "#")
        h.erase(h.begin());
      else if (!h.empty())
        h[0].remove_prefix(1);
      if (h.empty())
        throw config::InputError(where(file, static_cast<std::int64_t>(k + 1)), "",
                                 "data before a \"# name name ...\" title line");
      for (const auto n : h) s.names.push_back(clean_name(n));
      s.columns.resize(s.names.size());
    }
    if (tok.size() != s.names.size())
      throw config::InputError(
          where(file, static_cast<std::int64_t>(k + 1)), "",
          fmt::format("expected {} columns, found {}", s.names.size(), tok.size()));
    for (std::size_t c = 0; c < tok.size(); ++c)
      s.columns[c].push_back(number_at(file, k + 1, tok[c], s.names[c]));
  }
  if (s.names.empty()) throw config::InputError(file.string(), "", "no data (empty series)");
  return s;
}

DemProfiles read_chunk_profiles(const std::filesystem::path& file) {
  const auto lines = read_lines(file, "profile file");
  DemProfiles p;
  std::vector<std::string> names;
  int c_coord = -1, c_rise = -1, c_vol = -1, c_mass = -1, c_mom = -1;
  std::size_t k = 0;
  auto at = [&](std::size_t line) { return where(file, static_cast<std::int64_t>(line)); };
  for (; k < lines.size(); ++k) {
    const auto tok = split(lines[k]);
    if (tok.empty()) continue;
    if (tok[0].front() != '#') break;
    if (tok.size() > 1 && tok[1] == "Chunk") {
      names.clear();
      for (std::size_t j = 1; j < tok.size(); ++j) names.push_back(clean_name(tok[j]));
    }
  }
  for (std::size_t j = 0; j < names.size(); ++j) {
    const int jj = static_cast<int>(j);
    if (names[j] == "Coord1") c_coord = jj;
    if (names[j] == "volume_rising") c_rise = jj;
    if (names[j] == "volume") c_vol = jj;
    if (names[j] == "mass") c_mass = jj;
    if (names[j] == "momentum_x") c_mom = jj;
  }
  if (c_coord < 0 || c_rise < 0 || c_vol < 0 || c_mass < 0 || c_mom < 0)
    throw config::InputError(
        at(std::max<std::size_t>(k, 1)), "",
        "unknown column layout: needs a \"# Chunk Coord1 ... v_volume_rising v_volume mass "
        "v_momentum_x\" header (fix ave/chunk of segmix's deck)");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  while (k < lines.size()) {
    const auto head = split(lines[k]);
    if (head.empty()) {
      ++k;
      continue;
    }
    std::int64_t step = 0, chunks = 0;
    if (head.size() != 3 || !parse_number(head[0], step) || !parse_number(head[1], chunks) ||
        chunks < 1)
      throw config::InputError(at(k + 1), "",
                               fmt::format("expected a block header \"STEP CHUNKS COUNT\", found "
                                           "\"{}\"",
                                           lines[k]));
    const bool first = p.step.empty();
    if (!first && static_cast<std::size_t>(chunks) != p.bin_y.size())
      throw config::InputError(
          at(k + 1), "", fmt::format("{} chunks, the first block had {}", chunks, p.bin_y.size()));
    p.step.push_back(step);
    ++k;
    for (std::int64_t b = 0; b < chunks; ++b, ++k) {
      if (k >= lines.size())
        throw config::InputError(at(k + 1), "",
                                 fmt::format("truncated block: {} chunks announced at step {}, "
                                             "the file ends after {}",
                                             chunks, step, b));
      const auto tok = split(lines[k]);
      if (tok.size() != names.size())
        throw config::InputError(
            at(k + 1), "", fmt::format("expected {} columns, found {}", names.size(), tok.size()));
      auto col = [&](int c) {
        return number_at(file, k + 1, tok[static_cast<std::size_t>(c)],
                         names[static_cast<std::size_t>(c)]);
      };
      if (first) p.bin_y.push_back(col(c_coord));
      const double vol = col(c_vol), mass = col(c_mass);
      p.c.push_back(vol > 0.0 ? col(c_rise) / vol : nan);
      p.ux.push_back(mass > 0.0 ? col(c_mom) / mass : nan);
    }
  }
  if (p.step.empty()) throw config::InputError(file.string(), "", "no data (empty profiles)");
  return p;
}

// ---- DumpSource ----

DumpSource::DumpSource(std::vector<std::filesystem::path> dumps, TypeMap types,
                       std::optional<std::filesystem::path> series_file,
                       std::optional<std::filesystem::path> profile_file, double dt)
    : dumps_(std::move(dumps)), types_(std::move(types)), dt_(dt) {
  if (series_file) series_ = read_series(*series_file);
  if (profile_file) profiles_ = read_chunk_profiles(*profile_file);
}

bool DumpSource::next(DemFrame& frame) {
  while (current_ < dumps_.size()) {
    if (!reader_) reader_ = std::make_unique<DumpReader>(dumps_[current_], types_);
    if (reader_->next(frame)) {
      last_frame_ = reader_->frame_location();
      frame.time = dt_ > 0.0 ? static_cast<double>(frame.step) * dt_
                             : std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    reader_.reset();
    ++current_;
  }
  return false;
}

std::string DumpSource::where() const { return last_frame_.empty() ? describe() : last_frame_; }

std::string DumpSource::describe() const {
  std::string s = "dump files";
  for (const auto& d : dumps_) {
    s += ' ';
    s += d.string();
  }
  return s;
}

}  // namespace segmix::io
