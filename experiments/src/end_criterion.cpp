#include "end_criterion.hpp"

#include <cmath>

#include "bytes.hpp"

namespace bb::exp {

std::optional<std::string> EndCriterion::observe(const Sample& s) {
    ek_max_ = std::max(ek_max_, s.ek);
    if (!baffles_) {
        if (s.t > kEarliest && s.ek < kEkOfE0 * e0_ && s.ek < kEkOfPeak * ek_max_)
            return "kinetic energy decayed (E_k < 0.2 % E_0 and < 1 % of its peak)";
        return std::nullopt;
    }
    for (size_t k = 0; k < best_.size(); ++k)
        if (!seen_ || s.watched[k] > best_[k]) {
            best_[k] = s.watched[k];
            best_t_[k] = s.t;
        }
    seen_ = true;
    ed_.emplace_back(s.t, s.ed);
    while (ed_.size() >= 2 && ed_[1].first <= s.t - kHold) ed_.pop_front();
    if (s.t <= kEarliest) return std::nullopt;
    for (double t : best_t_)
        if (s.t - t < kHold) return std::nullopt;
    if (ledger_) {
        if (ed_.front().first > s.t - kHold) return std::nullopt;
        if (!(s.ed - ed_.front().second < kEdSettled * e0_)) return std::nullopt;
        return "peaks passed (no new force or run-up maximum for 0.5 s) and E_d settled "
               "(< 0.5 % of E_0 in 0.5 s)";
    }
    if (!(s.ek < kEkOfPeak * ek_max_)) return std::nullopt;
    return "peaks passed (no new force or run-up maximum for 0.5 s) and E_k < 1 % of its peak";
}

std::string EndCriterion::save_state() const {
    ByteWriter w;
    w.pod(ek_max_);
    w.pod(best_);
    w.pod(best_t_);
    w.pod(static_cast<uint8_t>(seen_));
    std::vector<double> ed;
    for (const auto& [t, e] : ed_) ed.insert(ed.end(), {t, e});
    w.doubles(ed);
    return w.bytes;
}

void EndCriterion::restore_state(const std::string& bytes) {
    ByteReader r(bytes);
    ek_max_ = r.pod<double>();
    best_ = r.pod<std::array<double, 4>>();
    best_t_ = r.pod<std::array<double, 4>>();
    seen_ = r.pod<uint8_t>() != 0;
    const std::vector<double> ed = r.doubles();
    if (ed.size() % 2 != 0 || !r.at_end()) throw UserError("corrupt end-criterion state");
    ed_.clear();
    for (size_t k = 0; k < ed.size(); k += 2) ed_.emplace_back(ed[k], ed[k + 1]);
}

}  // namespace bb::exp
