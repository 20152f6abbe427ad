#pragma once
// Materials and the material-pair table (kept apart from particles, one entry per pair).
// Effective constants of the contact law (engine/README.md, "Contact law"; Hertz–Mindlin no-slip
// with EDEM damping, paper Appendix Eqs. 22–23):
//   1/E* = (1-ν1²)/E1 + (1-ν2²)/E2,   1/G* = 2(2-ν1)(1+ν1)/E1 + 2(2-ν2)(1+ν2)/E2,
//   β = ln e / sqrt(ln² e + π²)  (negative for e < 1; β = 0 for e = 1).
#include <string>
#include <vector>

namespace bb::engine {

struct Material {
    std::string name;
    double density = 0;  // kg/m³ (unused for walls)
    double young = 0;    // Pa
    double poisson = 0;
};

// What a pair of materials does in contact: the inputs of Table 1.
struct PairInput {
    double restitution = 0.5;
    double friction = 0.5;          // μ_s, Coulomb
    double rolling_friction = 0.0;  // μ_r, EDEM type A
};

// Derived constants for one material pair, ready for the force kernel.
struct PairConstants {
    double e_star = 0;       // E*
    double g_star = 0;       // G*
    double beta = 0;         // β (≤ 0)
    double damp = 0;         // -2 sqrt(5/6) β  (≥ 0): γ = damp * sqrt(S m*)
    double tdamp_ratio = 0;  // sqrt(S_t/S_n) = sqrt(4 G*/E*): γ_t = γ_n * tdamp_ratio
    double friction = 0;
    double rolling_friction = 0;
    double restitution = 0;
};

double effective_young(const Material& a, const Material& b);
double effective_shear(const Material& a, const Material& b);
double damping_beta(double restitution);

class MaterialTable {
  public:
    int add(const Material& m);  // returns the material index
    // Sets the contact inputs for a pair (symmetric). Every pair that can meet must be set.
    void set_pair(int a, int b, const PairInput& in);
    int size() const { return static_cast<int>(materials_.size()); }
    const Material& material(int i) const { return materials_.at(static_cast<size_t>(i)); }
    int find(const std::string& name) const;  // -1 if absent
    bool pair_set(int a, int b) const;
    const PairConstants& pair(int a, int b) const {
        return pairs_[static_cast<size_t>(a) * materials_.size() + static_cast<size_t>(b)];
    }
    bool any_rolling_friction() const;

  private:
    void grow();
    std::vector<Material> materials_;
    std::vector<PairConstants> pairs_;
    std::vector<char> set_;
};

// Rayleigh time of a sphere of radius R: T_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766), G = E/(2(1+ν)).
double rayleigh_time(double radius, const Material& m);

}  // namespace bb::engine
