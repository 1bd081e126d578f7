// Checkpoint and restart of FEM runs (format in fem/checkpoint.hpp).
#include "fem/checkpoint.hpp"

#include <fmt/format.h>

#include <cstring>
#include <system_error>
#include <type_traits>
#include <vector>

#include "io/hash.hpp"
#include "io/json_summary.hpp"

namespace tearlab::fem {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[16] = "TEARLAB-FEMCKPT";  // 15 characters and the terminating NUL
using io::kByteOrderMark;
constexpr std::uint32_t kTagModel = io::four_cc("MODL"), kTagSolver = io::four_cc("SOLV"),
                        kTagLoop = io::four_cc("LOOP"), kTagEnd = io::four_cc("END ");
// magic, byte-order mark, version: the size field follows
constexpr std::size_t kSizeOffset = sizeof kMagic + 2 * sizeof(std::uint32_t);

/// Serialises into a byte string.
struct Out {
  std::string b;
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void vec(const Eigen::VectorXd& v) {
    pod(static_cast<std::uint64_t>(v.size()));
    b.append(reinterpret_cast<const char*>(v.data()), static_cast<std::size_t>(v.size()) * sizeof(double));
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(v.size()));
    b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};

/// Reads from a byte string; every read past the end throws FemCheckpointError("truncated").
struct In {
  const std::string& b;
  const fs::path& path;
  std::size_t pos = 0;
  void need(std::size_t n) const {
    if (n > b.size() - pos) throw FemCheckpointError(path, "truncated or corrupt (a field runs past the end)");
  }
  template <class T>
  T pod() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, b.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  std::size_t count(std::size_t elem) {
    const auto n = pod<std::uint64_t>();
    if (n > (b.size() - pos) / elem) throw FemCheckpointError(path, "truncated or corrupt (an array runs past the end)");
    return static_cast<std::size_t>(n);
  }
  Eigen::VectorXd vec() {
    const std::size_t n = count(sizeof(double));
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    std::memcpy(v.data(), b.data() + pos, n * sizeof(double));
    pos += n * sizeof(double);
    return v;
  }
  template <class T>
  std::vector<T> array() {
    const std::size_t n = count(sizeof(T));
    std::vector<T> v(n);
    std::memcpy(v.data(), b.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
    return v;
  }
  void expect_tag(std::uint32_t t, const char* name) {
    if (pod<std::uint32_t>() != t) throw FemCheckpointError(path, fmt::format("corrupt (section {} not found)", name));
  }
};

void put_book(Out& o, const EnergyBook& b) {
  for (double v : {b.elastic, b.plastic, b.deleted, b.contact, b.friction, b.regularisation, b.kinetic,
                   b.external_work, b.tool_work, b.damping, b.numerical})
    o.pod(v);
}
EnergyBook get_book(In& in) {
  EnergyBook b;
  for (double* v : {&b.elastic, &b.plastic, &b.deleted, &b.contact, &b.friction, &b.regularisation, &b.kinetic,
                    &b.external_work, &b.tool_work, &b.damping, &b.numerical})
    *v = in.pod<double>();
  return b;
}

/// Reads the file, checks magic, byte order, version, size and checksum; returns its bytes and
/// the header, leaving `in.pos` at the first section.
FemCheckpointInfo read_verified(const fs::path& path, std::string& bytes) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw FemCheckpointError(path, "missing");
  try {
    bytes = io::read_file_bytes(path);
  } catch (const std::exception& e) {
    throw FemCheckpointError(path, std::string("unreadable: ") + e.what());
  }
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw FemCheckpointError(path, "not an FEM checkpoint of tearlab (wrong magic)");
  In in{bytes, path, sizeof kMagic};
  if (in.pod<std::uint32_t>() != kByteOrderMark)
    throw FemCheckpointError(path, "written on a machine of the other byte order");
  FemCheckpointInfo info;
  info.version = in.pod<std::uint32_t>();
  if (info.version != kFemCheckpointVersion)
    throw FemCheckpointError(path, fmt::format("format version {}, this build reads {}", info.version,
                                               kFemCheckpointVersion));
  const auto size = in.pod<std::uint64_t>();
  if (size != bytes.size())
    throw FemCheckpointError(path, fmt::format("truncated or padded: {} bytes, its header says {}", bytes.size(), size));
  if (bytes.size() < kSizeOffset + 8 + 12) throw FemCheckpointError(path, "truncated");
  // checksum over everything before the trailing u64
  io::Fnv1a64 f;
  f.add(bytes.data(), bytes.size() - sizeof(std::uint64_t));
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
  if (stored != f.h) throw FemCheckpointError(path, "corrupt (checksum mismatch)");
  info.scenario_hash = in.pod<std::uint64_t>();
  info.reference_fingerprint = in.pod<std::uint64_t>();
  info.nodes = in.pod<std::int64_t>();
  info.faces = in.pod<std::int64_t>();
  info.points = in.pod<std::int64_t>();
  info.steps = in.pod<std::int64_t>();
  info.lambda = in.pod<double>();
  info.ranks = in.pod<std::int32_t>();
  return info;
}

constexpr std::size_t kHeaderEnd = kSizeOffset + sizeof(std::uint64_t) + 2 * sizeof(std::uint64_t) +
                                   4 * sizeof(std::int64_t) + sizeof(double) + sizeof(std::int32_t);

}  // namespace

FemCheckpointError::FemCheckpointError(const fs::path& path, const std::string& reason)
    : std::runtime_error(path.string() + ": " + reason), path_(path), reason_(reason) {}

std::uint64_t fem_reference_fingerprint(const ShellModel& m) {
  io::Fnv1a64 f;
  f.add_pod(static_cast<std::int64_t>(m.nodes()));
  f.add_pod(static_cast<std::int64_t>(m.faces()));
  f.add(m.mesh().X.data(), static_cast<std::size_t>(m.mesh().X.size()) * sizeof(double));
  for (int k = 0; k < m.faces(); ++k) f.add(m.face(k).data(), 3 * sizeof(int));
  const ThicknessQuadrature& q = m.quadrature();
  f.add(q.z.data(), q.z.size() * sizeof(double));
  f.add(q.w.data(), q.w.size() * sizeof(double));
  return f.h;
}

void write_fem_checkpoint(const fs::path& path, std::uint64_t scenario_hash, const ShellModel& m,
                          const ShellSolver& solver, const FemLoopState& loop, int ranks, bool sync) {
  Out o;
  o.b.append(kMagic, sizeof kMagic);
  o.pod(kByteOrderMark);
  o.pod(kFemCheckpointVersion);
  o.pod(std::uint64_t{0});  // size, filled in below
  o.pod(scenario_hash);
  o.pod(fem_reference_fingerprint(m));
  o.pod(static_cast<std::int64_t>(m.nodes()));
  o.pod(static_cast<std::int64_t>(m.faces()));
  o.pod(static_cast<std::int64_t>(m.quadrature().z.size()));
  o.pod(loop.steps);
  const ShellSolverState st = solver.state();
  o.pod(st.lambda);
  o.pod(static_cast<std::int32_t>(ranks));

  const ShellModel::RunState rs = m.run_state();
  o.pod(kTagModel);
  o.array(rs.alive);
  o.vec(rs.frozen);
  {
    std::vector<double> pts;  // 4 per point: eps_p (3, Voigt), eq_plastic
    pts.reserve(4 * rs.points.size());
    for (const PointState& p : rs.points) pts.insert(pts.end(), {p.eps_p[0], p.eps_p[1], p.eps_p[2], p.eq_plastic});
    o.array(pts);
  }

  o.pod(kTagSolver);
  o.vec(st.x);
  o.vec(st.v);
  o.vec(st.a);
  o.vec(st.x_prev);
  o.pod(st.lambda);
  o.pod(st.last_increment);
  o.pod(st.previous_increment);
  put_book(o, st.book);
  o.pod(static_cast<std::int64_t>(st.newton_total));
  o.pod(static_cast<std::int64_t>(st.relaxed_only));
  {
    std::vector<double> fp;  // 3 per obstacle
    for (const Eigen::Vector3d& f : st.force_prev) fp.insert(fp.end(), {f.x(), f.y(), f.z()});
    o.array(fp);
  }

  o.pod(kTagLoop);
  for (double v : {loop.next_history, loop.next_frame, loop.next_checkpoint, loop.increment}) o.pod(v);
  for (std::int64_t v : {loop.steps, loop.newton_iterations, loop.cutbacks, loop.deleted}) o.pod(v);
  o.pod(loop.assembly_s);
  o.pod(loop.solve_s);

  o.pod(kTagEnd);
  const std::uint64_t total = o.b.size() + sizeof(std::uint64_t);
  std::memcpy(o.b.data() + kSizeOffset, &total, sizeof total);
  io::Fnv1a64 f;
  f.add(o.b.data(), o.b.size());
  o.pod(f.h);
  io::atomic_write_file(path, o.b, sync);
}

FemCheckpointInfo verify_fem_checkpoint(const fs::path& path) {
  std::string bytes;
  return read_verified(path, bytes);
}

FemCheckpointInfo load_fem_checkpoint(const fs::path& path, std::uint64_t scenario_hash, ShellModel& m,
                                      ShellSolver& solver, FemLoopState& loop) {
  std::string bytes;
  const FemCheckpointInfo info = read_verified(path, bytes);
  if (info.scenario_hash != scenario_hash)
    throw FemCheckpointError(path, "written for another scenario (was scenario.resolved.toml edited?)");
  if (info.nodes != m.nodes() || info.faces != m.faces() ||
      info.points != static_cast<std::int64_t>(m.quadrature().z.size()))
    throw FemCheckpointError(path, fmt::format("written for a mesh of {} nodes, {} faces, {} thickness points; this "
                                               "run has {}, {}, {}",
                                               info.nodes, info.faces, info.points, m.nodes(), m.faces(),
                                               m.quadrature().z.size()));
  if (info.reference_fingerprint != fem_reference_fingerprint(m))
    throw FemCheckpointError(path, "written for another reference mesh (same sizes, different positions or faces)");
  In in{bytes, path, kHeaderEnd};
  in.expect_tag(kTagModel, "MODL");
  ShellModel::RunState rs;
  rs.alive = in.array<char>();
  rs.frozen = in.vec();
  {
    const std::vector<double> pts = in.array<double>();
    if (pts.size() % 4 != 0) throw FemCheckpointError(path, "corrupt (point states)");
    rs.points.resize(pts.size() / 4);
    for (std::size_t k = 0; k < rs.points.size(); ++k) {
      rs.points[k].eps_p = Voigt(pts[4 * k], pts[4 * k + 1], pts[4 * k + 2]);
      rs.points[k].eq_plastic = pts[4 * k + 3];
    }
  }
  in.expect_tag(kTagSolver, "SOLV");
  ShellSolverState st;
  st.x = in.vec();
  st.v = in.vec();
  st.a = in.vec();
  st.x_prev = in.vec();
  st.lambda = in.pod<double>();
  st.last_increment = in.pod<double>();
  st.previous_increment = in.pod<double>();
  st.book = get_book(in);
  st.newton_total = static_cast<int>(in.pod<std::int64_t>());
  st.relaxed_only = static_cast<int>(in.pod<std::int64_t>());
  {
    const std::vector<double> fp = in.array<double>();
    if (fp.size() % 3 != 0) throw FemCheckpointError(path, "corrupt (obstacle forces)");
    for (std::size_t k = 0; k < fp.size(); k += 3) st.force_prev.emplace_back(fp[k], fp[k + 1], fp[k + 2]);
  }
  in.expect_tag(kTagLoop, "LOOP");
  FemLoopState lp;
  lp.next_history = in.pod<double>();
  lp.next_frame = in.pod<double>();
  lp.next_checkpoint = in.pod<double>();
  lp.increment = in.pod<double>();
  lp.steps = in.pod<std::int64_t>();
  lp.newton_iterations = in.pod<std::int64_t>();
  lp.cutbacks = in.pod<std::int64_t>();
  lp.deleted = in.pod<std::int64_t>();
  lp.assembly_s = in.pod<double>();
  lp.solve_s = in.pod<double>();
  in.expect_tag(kTagEnd, "END");
  if (in.pos + sizeof(std::uint64_t) != bytes.size()) throw FemCheckpointError(path, "corrupt (trailing bytes)");
  // sizes of the sections against the model before anything changes
  const std::size_t np = m.quadrature().z.size();
  if (rs.alive.size() != static_cast<std::size_t>(m.faces()) || rs.frozen.size() != m.dofs() ||
      rs.points.size() != np * static_cast<std::size_t>(m.faces()) || st.x.size() != m.dofs() ||
      st.v.size() != m.dofs() || st.a.size() != m.dofs() || (st.x_prev.size() != 0 && st.x_prev.size() != m.dofs()) ||
      st.force_prev.size() != static_cast<std::size_t>(solver.obstacles()))
    throw FemCheckpointError(path, "corrupt (section sizes do not fit the model)");
  try {
    m.restore_run_state(rs);
    solver.restore(st);
  } catch (const std::invalid_argument& e) {
    throw FemCheckpointError(path, e.what());
  }
  loop = lp;
  return info;
}

}  // namespace tearlab::fem
