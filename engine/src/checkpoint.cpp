// Checkpoints of a Simulation (engine/README.md, "Checkpoints"): the state as a byte buffer or a
// file, in this machine's binary layout.
//
// Layout: the 8-byte magic "bbstate\0", a uint32 format version, a uint32 byte-order mark
// (0x01020304), then the fields below in order — scalars as their bytes, a vector as its uint64
// length and its elements, a string as its uint64 length and its characters — and the 8-byte
// trailer "bbstend\0". One list of fields (StateAccess) serves both directions.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <type_traits>

#include "bb/engine/simulation.hpp"
#include "io/atomic_write.hpp"
#include "io/error.hpp"

namespace bb::engine {

namespace {

constexpr char kMagic[8] = {'b', 'b', 's', 't', 'a', 't', 'e', '\0'};
constexpr char kTrailer[8] = {'b', 'b', 's', 't', 'e', 'n', 'd', '\0'};
constexpr uint32_t kVersion = 1;
constexpr uint32_t kByteOrder = 0x01020304;

[[noreturn]] void bad_state(const std::string& what) {
    throw UserError("simulation state: " + what + "; save it again with this program");
}

// Writes fields.
class Out {
  public:
    template <class T>
    void pod(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const auto* b = reinterpret_cast<const char*>(&v);
        bytes.append(b, sizeof(T));
    }
    template <class T>
    void vec(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        pod(static_cast<uint64_t>(v.size()));
        bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
    }
    void str(const std::string& s) {
        pod(static_cast<uint64_t>(s.size()));
        bytes.append(s);
    }
    void strs(const std::vector<std::string>& v) {
        pod(static_cast<uint64_t>(v.size()));
        for (const std::string& s : v) str(s);
    }
    template <class V>
    void count(const V& v) {
        pod(static_cast<uint64_t>(v.size()));
    }
    std::string bytes;
};

// Reads the same fields back, checking every length against what is left.
class In {
  public:
    explicit In(std::string_view b) : b_(b) {}
    template <class T>
    void pod(T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        std::memcpy(reinterpret_cast<char*>(&v), take(sizeof(T)), sizeof(T));
    }
    template <class T>
    void vec(std::vector<T>& v) {
        const uint64_t n = length(sizeof(T));
        v.resize(n);
        if (n) std::memcpy(reinterpret_cast<char*>(v.data()), take(n * sizeof(T)), n * sizeof(T));
    }
    void str(std::string& s) {
        const uint64_t n = length(1);
        s.assign(take(n), n);
    }
    void strs(std::vector<std::string>& v) {
        v.resize(length(sizeof(uint64_t)));
        for (std::string& s : v) str(s);
    }
    template <class V>
    void count(V& v) {
        v.resize(length(1));
    }
    size_t left() const { return b_.size() - pos_; }

  private:
    const char* take(size_t k) {
        if (k > left()) bad_state("truncated");
        const char* p = b_.data() + pos_;
        pos_ += k;
        return p;
    }
    // A stored length, plausible for elements of at least `min_size` bytes.
    uint64_t length(size_t min_size) {
        uint64_t n;
        pod(n);
        if (n > left() / min_size) bad_state("truncated or corrupt (a length runs past the end)");
        return n;
    }
    std::string_view b_;
    size_t pos_ = 0;
};

}  // namespace

// The fields of a Simulation's state, in file order, for both directions.
struct StateAccess {
    // The physical configuration (not the label, threads or watchdog limits: see the header).
    template <class IO, class C>
    static void config(IO& io, C& c) {
        io.pod(c.dt);
        io.pod(c.gravity);
        io.pod(c.skin);
        io.pod(c.periodic_y);
        io.pod(c.y_lo);
        io.pod(c.y_hi);
        io.pod(c.outlet);
        io.pod(c.outlet_x);
        io.pod(c.ledger);
        io.pod(c.datum);
        io.pod(c.max_dt_over_rayleigh);
        io.pod(c.force_dt);
    }
    template <class IO, class P>
    static void particles(IO& io, P& p) {
        io.vec(p.pos);
        io.vec(p.vel);
        io.vec(p.omega);
        io.vec(p.force);
        io.vec(p.torque);
        io.vec(p.omega_hat);
        io.vec(p.vel_pred);
        io.vec(p.omega_pred);
        io.vec(p.pos_at_build);
        io.vec(p.pos_at_walls);
        io.vec(p.radius);
        io.vec(p.inv_radius);
        io.vec(p.mass);
        io.vec(p.inv_mass);
        io.vec(p.inv_inertia);
        io.vec(p.material);
        io.vec(p.species);
        io.vec(p.id);
        io.vec(p.leaving);
        io.vec(p.wall_id);
        io.vec(p.wall_xi);
        io.vec(p.wall_force);
    }
    template <class IO, class W>
    static void wall(IO& io, W& w) {
        io.pod(w.kind);
        io.pod(w.point);
        io.pod(w.normal);
        io.pod(w.lo);
        io.pod(w.hi);
        io.pod(w.ref);
        io.pod(w.material);
        io.str(w.tag);
        io.pod(w.ledger_class);
        io.pod(w.active);
        io.pod(w.velocity);
        io.pod(w.moved);
    }
    template <class IO, class L>
    static void ledger(IO& io, L& l) {
        io.strs(l.class_names);
        io.vec(l.normal);
        io.vec(l.tangential);
        io.vec(l.rolling);
        io.pod(l.removed_kinetic);
        io.pod(l.removed_potential);
        io.pod(l.removed_mass);
        io.pod(l.removed_count);
        io.pod(l.elastic);
        io.pod(l.wall_work);
    }
    // Everything but the materials.
    template <class IO, class S>
    static void body(IO& io, S& s) {
        config(io, s.cfg_);
        particles(io, s.p_);
        io.count(s.walls_);
        for (auto& w : s.walls_) wall(io, w);
        io.vec(s.loads_);
        ledger(io, s.ledger_);
        io.pod(s.stats_);
        io.pod(s.time_);
        io.pod(s.next_id_);
        io.pod(s.need_rebuild_);
        io.pod(s.need_wall_slots_);
        io.pod(s.shift_);
        io.pod(s.dt_checked_);
        io.pod(s.energy_ref_set_);
        io.pod(s.energy_ref_);
        io.pod(s.steps_since_energy_check_);
        io.pod(s.moving_walls_);
        io.pod(s.max_radius_);
        io.pod(s.steps_since_build_);
        io.vec(s.list_.row_start_);
        io.vec(s.list_.nbr_);
        io.vec(s.list_.xi_);
        io.vec(s.removed_);
    }
    // Materials: each material, then each pair that is set, by its inputs (set_pair derives
    // the same constants from them).
    static void materials(Out& io, const MaterialTable& mt) {
        io.pod(static_cast<uint64_t>(mt.size()));
        for (int a = 0; a < mt.size(); ++a) {
            const Material& m = mt.material(a);
            io.str(m.name);
            io.pod(m.density);
            io.pod(m.young);
            io.pod(m.poisson);
        }
        for (int a = 0; a < mt.size(); ++a)
            for (int b = a; b < mt.size(); ++b) {
                if (!mt.pair_set(a, b)) continue;
                const PairConstants& c = mt.pair(a, b);
                io.pod(static_cast<int32_t>(a));
                io.pod(static_cast<int32_t>(b));
                io.pod(PairInput{c.restitution, c.friction, c.rolling_friction});
            }
        io.pod(static_cast<int32_t>(-1));
    }
    static MaterialTable materials(In& io) {
        MaterialTable mt;
        uint64_t n;
        io.pod(n);
        if (n > io.left()) bad_state("corrupt material count");
        for (uint64_t k = 0; k < n; ++k) {
            Material m;
            io.str(m.name);
            io.pod(m.density);
            io.pod(m.young);
            io.pod(m.poisson);
            mt.add(m);
        }
        for (;;) {
            int32_t a;
            io.pod(a);
            if (a < 0) break;
            int32_t b;
            PairInput in;
            io.pod(b);
            io.pod(in);
            if (a >= mt.size() || b < 0 || b >= mt.size()) bad_state("corrupt material pair");
            mt.set_pair(a, b, in);
        }
        return mt;
    }
    static void check(const Simulation& s);
};

// The restored arrays must fit together before a step may index them.
void StateAccess::check(const Simulation& s) {
    const Particles& p = s.p_;
    const size_t n = p.size(), nw = s.walls_.size();
    const std::vector<size_t> sizes = {
        p.vel.size(),          p.omega.size(),       p.force.size(),      p.torque.size(),
        p.omega_hat.size(),    p.vel_pred.size(),    p.omega_pred.size(), p.pos_at_build.size(),
        p.pos_at_walls.size(), p.radius.size(),      p.inv_radius.size(), p.mass.size(),
        p.inv_mass.size(),     p.inv_inertia.size(), p.material.size(),   p.species.size(),
        p.id.size(),           p.leaving.size()};
    for (size_t k : sizes)
        if (k != n) bad_state("corrupt particle arrays");
    if (p.wall_id.size() != n * kWallSlots || p.wall_xi.size() != n * kWallSlots ||
        p.wall_force.size() != n * kWallSlots)
        bad_state("corrupt wall slots");
    for (int32_t m : p.material)
        if (m < 0 || m >= s.mats_.size()) bad_state("a particle material out of range");
    for (int32_t w : p.wall_id)
        if (w < -1 || w >= static_cast<int32_t>(nw)) bad_state("a wall slot out of range");
    const size_t ncls = s.ledger_.class_names.size();
    if (ncls == 0 || s.ledger_.normal.size() != ncls || s.ledger_.tangential.size() != ncls ||
        s.ledger_.rolling.size() != ncls || s.loads_.size() != nw)
        bad_state("corrupt ledger or wall loads");
    for (const Wall& w : s.walls_)
        if (w.ledger_class < 1 || static_cast<size_t>(w.ledger_class) >= ncls || w.material < 0 ||
            w.material >= s.mats_.size())
            bad_state("corrupt wall");
    const auto& rs = s.list_.row_start_;
    const auto& nb = s.list_.nbr_;
    if (rs.empty() && !s.need_rebuild_) bad_state("no neighbour list and no rebuild due");
    if (!rs.empty()) {
        if (rs.size() != n + 1 || rs[0] != 0 || static_cast<size_t>(rs[n]) != nb.size() ||
            s.list_.xi_.size() != nb.size())
            bad_state("corrupt neighbour list");
        for (size_t i = 0; i < n; ++i)
            if (rs[i + 1] < rs[i]) bad_state("corrupt neighbour list");
        for (int32_t j : nb)
            if (j < 0 || static_cast<size_t>(j) >= n) bad_state("corrupt neighbour list");
    }
}

std::string Simulation::save_state() const {
    Out io;
    io.bytes.append(kMagic, sizeof kMagic);
    io.pod(kVersion);
    io.pod(kByteOrder);
    StateAccess::materials(io, mats_);
    StateAccess::body(io, *this);
    io.bytes.append(kTrailer, sizeof kTrailer);
    return std::move(io.bytes);
}

void Simulation::restore_state(std::string_view bytes) {
    if (bytes.size() < sizeof kMagic + 8 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
        bad_state("not a bafflebench simulation state");
    In io(bytes.substr(sizeof kMagic));
    uint32_t version, order;
    io.pod(version);
    io.pod(order);
    if (order != kByteOrder) bad_state("written on a machine of another byte order");
    if (version != kVersion)
        bad_state("format version " + std::to_string(version) + ", this program reads " +
                  std::to_string(kVersion));
    // Read into a copy: a bad state leaves this Simulation as it was.
    Simulation s(MaterialTable{}, cfg_);
    s.mats_ = StateAccess::materials(io);
    StateAccess::body(io, s);
    if (io.left() != sizeof kTrailer ||
        std::memcmp(bytes.data() + bytes.size() - sizeof kTrailer, kTrailer, sizeof kTrailer) != 0)
        bad_state("truncated or corrupt (no end marker where it belongs)");
    StateAccess::check(s);
    // This Simulation's label, threads and watchdog limits stay; the physics comes from the state.
    const SimulationConfig mine = cfg_;
    *this = std::move(s);
    cfg_.label = mine.label;
    cfg_.threads = mine.threads;
    cfg_.adaptive_threads = mine.adaptive_threads;
    cfg_.parallel_min_particles = mine.parallel_min_particles;
    cfg_.max_overlap_ratio = mine.max_overlap_ratio;
    cfg_.max_energy_growth = mine.max_energy_growth;
    cfg_.energy_check_interval = mine.energy_check_interval;
    energy_check_every_ =
        std::max(1LL, static_cast<long long>(cfg_.energy_check_interval / cfg_.dt + 0.5));
    rolling_ = mats_.any_rolling_friction();
    forces_.set_chunks(p_.size());
}

void Simulation::save_state_file(const std::string& path) const {
    io::write_file_atomically(path, save_state(), "the simulation state");
}

void Simulation::restore_state_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw UserError("cannot read simulation state '" + path + "'");
    const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    restore_state(bytes);
}

}  // namespace bb::engine
