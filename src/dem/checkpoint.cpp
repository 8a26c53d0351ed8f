#include "segmix/dem/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <type_traits>

#include "segmix/config/input_error.hpp"
#include "segmix/io/atomic_output.hpp"

namespace segmix::dem {

namespace {

constexpr char kMagic[8] = {'S', 'G', 'M', 'X', 'D', 'E', 'M', '\0'};

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) buf_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_str(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf_.append(s);
  }
  const std::string& data() const { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(std::string data, std::string source) : buf_(std::move(data)), src_(std::move(source)) {}
  template <class T>
  T get() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, buf_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void get_vec(std::vector<T>& v) {
    const auto n = get<std::uint64_t>();
    need(n * sizeof(T));
    v.resize(n);
    if (n > 0) std::memcpy(v.data(), buf_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  std::string get_str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = buf_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > buf_.size()) throw config::InputError(src_, "", "checkpoint is truncated");
  }
  std::string buf_;
  std::string src_;
  std::size_t pos_ = 0;
};

void put_origin(Writer& w, const CaseOrigin& o) {
  w.put_str(o.text);
  w.put_str(o.source);
  w.put<std::uint64_t>(o.overrides.size());
  for (const auto& s : o.overrides) w.put_str(s);
}

CaseOrigin get_origin(Reader& r) {
  CaseOrigin o;
  o.text = r.get_str();
  o.source = r.get_str();
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < n; ++k) o.overrides.push_back(r.get_str());
  return o;
}

template <class Visit>
void visit_measurements(Measurements& m, Visit&& v) {
  for (auto* a : {&m.t,
                  &m.yR,
                  &m.wall_y,
                  &m.wall_pressure,
                  &m.bottom_pressure,
                  &m.phi,
                  &m.kinetic_energy,
                  &m.msd,
                  &m.profile_t,
                  &m.c,
                  &m.ux,
                  &m.pressure,
                  &m.phi_y,
                  &m.w_vol_rising,
                  &m.w_vol_total,
                  &m.w_mass,
                  &m.w_mom,
                  &m.w_force,
                  &m.dev_mass,
                  &m.dev_mom,
                  &m.dev_mass_y})
    v(*a);
}

Reader open_checkpoint(const std::filesystem::path& path) {
  const std::string src = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw config::InputError(src, "", "cannot open the checkpoint");
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (all.size() < 32 || std::memcmp(all.data(), kMagic, 8) != 0)
    throw config::InputError(src, "", "not a segmix DEM checkpoint");
  std::uint32_t version;
  std::memcpy(&version, all.data() + 8, 4);
  if (version != kCheckpointVersion)
    throw config::InputError(
        src, "",
        "checkpoint version " + std::to_string(version) +
            " was written by another segmix; this "
            "build reads version " +
            std::to_string(kCheckpointVersion) +
            " only: continue the run with the segmix that wrote it, or run the case again "
            "from its file (segmix dem CASE)");
  std::uint64_t size;
  std::memcpy(&size, all.data() + 16, 8);
  if (all.size() != 24 + size + 8) throw config::InputError(src, "", "checkpoint is truncated");
  std::string payload = all.substr(24, size);
  std::uint64_t sum;
  std::memcpy(&sum, all.data() + 24 + size, 8);
  if (sum != fnv1a(payload)) throw config::InputError(src, "", "checkpoint checksum mismatch");
  return Reader(std::move(payload), src);
}

}  // namespace

void write_checkpoint(const std::filesystem::path& path, const ShearCell& cell,
                      const CaseOrigin& origin) {
  Writer w;
  put_origin(w, origin);
  const Engine& e = cell.engine();
  w.put(e.time());
  w.put(e.steps());
  w.put(e.rebuilds());
  // bit 0: rebuild before the next step; bit 1: rebuild after it (a pending trigger)
  w.put<std::uint8_t>(static_cast<std::uint8_t>((e.needs_rebuild() ? 1 : 0) |
                                                (e.rebuild_after_next_step() ? 2 : 0)));
  w.put(e.top_wall());
  Stabiliser st = const_cast<ShearCell&>(cell).engine().stabiliser();
  w.put(st);
  auto& p = const_cast<Particles&>(e.particles());
  p.for_each_array([&](std::vector<double>& a) { w.put_vec(a); },
                   [&](std::vector<std::int32_t>& a) { w.put_vec(a); });
  const NeighbourList& nl = e.neighbours();
  w.put_vec(nl.offset);
  w.put_vec(nl.neighbour);
  w.put_vec(nl.spring);
  w.put(cell.state());
  auto& m = const_cast<Measurements&>(cell.measurements());
  w.put(m.bins);
  w.put(m.w_samples);
  w.put(m.dev_samples);
  w.put(m.settle_time);
  w.put(m.settled_bottom_pressure);
  w.put(m.settled_height);
  visit_measurements(m, [&](std::vector<double>& a) { w.put_vec(a); });

  const std::string& payload = w.data();
  io::AtomicOutput out(path);
  {
    const int fd = ::open(out.temporary_path().c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0)
      throw std::runtime_error("cannot write checkpoint " + out.temporary_path().string());
    std::string head(kMagic, 8);
    const std::uint32_t version = kCheckpointVersion, reserved = 0;
    const std::uint64_t size = payload.size(), sum = fnv1a(payload);
    head.append(reinterpret_cast<const char*>(&version), 4);
    head.append(reinterpret_cast<const char*>(&reserved), 4);
    head.append(reinterpret_cast<const char*>(&size), 8);
    bool ok = true;
    auto write_all = [&](const char* d, std::size_t n) {
      while (n > 0 && ok) {
        const ssize_t k = ::write(fd, d, n);
        if (k <= 0)
          ok = false;
        else {
          d += k;
          n -= static_cast<std::size_t>(k);
        }
      }
    };
    write_all(head.data(), head.size());
    write_all(payload.data(), payload.size());
    write_all(reinterpret_cast<const char*>(&sum), 8);
    if (::fsync(fd) != 0) ok = false;
    if (::close(fd) != 0) ok = false;
    if (!ok) throw std::runtime_error("I/O error writing checkpoint " + path.string());
  }
  out.publish();
}

CaseOrigin read_checkpoint_origin(const std::filesystem::path& path) {
  Reader r = open_checkpoint(path);
  return get_origin(r);
}

namespace {

// The part of a checkpoint before the particle arrays.
struct EngineHead {
  double time = 0.0;
  std::int64_t steps = 0, rebuilds = 0;
  std::uint8_t rebuild_flags = 0;
  TopWall wall;
  Stabiliser stabiliser;
};

EngineHead read_head(Reader& r) {
  (void)get_origin(r);
  EngineHead h;
  h.time = r.get<double>();
  h.steps = r.get<std::int64_t>();
  h.rebuilds = r.get<std::int64_t>();
  h.rebuild_flags = r.get<std::uint8_t>();
  h.wall = r.get<TopWall>();
  h.stabiliser = r.get<Stabiliser>();
  return h;
}

void read_particles(Reader& r, Particles& p) {
  p.for_each_array([&](std::vector<double>& a) { r.get_vec(a); },
                   [&](std::vector<std::int32_t>& a) { r.get_vec(a); });
}

// Everything after the particle arrays, into a cell that holds them.
void read_rest(Reader& r, const EngineHead& h, ShearCell& cell) {
  Engine& e = cell.engine();
  e.set_time(h.time);
  e.set_steps(h.steps);
  e.set_rebuilds(h.rebuilds);
  e.set_needs_rebuild((h.rebuild_flags & 1) != 0);
  e.set_rebuild_after_next_step((h.rebuild_flags & 2) != 0);
  e.top_wall() = h.wall;
  e.stabiliser() = h.stabiliser;
  NeighbourList& nl = e.neighbours();
  r.get_vec(nl.offset);
  r.get_vec(nl.neighbour);
  r.get_vec(nl.spring);
  e.rebuild_reverse_index();
  cell.restore(r.get<ShearCell::State>());
  Measurements& m = cell.measurements();
  m.bins = r.get<Bins>();
  m.w_samples = r.get<std::int64_t>();
  m.dev_samples = r.get<std::int64_t>();
  m.settle_time = r.get<double>();
  m.settled_bottom_pressure = r.get<double>();
  m.settled_height = r.get<double>();
  visit_measurements(m, [&](std::vector<double>& a) { r.get_vec(a); });
}

}  // namespace

void restore_checkpoint(const std::filesystem::path& path, ShearCell& cell) {
  Reader r = open_checkpoint(path);
  const EngineHead h = read_head(r);
  read_particles(r, cell.engine().particles());
  read_rest(r, h, cell);
}

ShearCell restore_shear_cell(const std::filesystem::path& path, const config::Case& c,
                             const DemParams& d) {
  Reader r = open_checkpoint(path);
  const EngineHead h = read_head(r);
  Particles p;
  read_particles(r, p);
  ShearCell cell(c, d, std::move(p));  // no fill: the particles are the checkpoint's
  read_rest(r, h, cell);
  return cell;
}

}  // namespace segmix::dem
