#pragma once
// Walls: infinite planes (a half-space: particles live on the side the normal points to) and
// axis-aligned boxes (baffles, the gate, side walls, a finite flume base). Each wall has a
// material, a tag (its energy-ledger class: walls with the same tag share one class), and an
// active flag; walls can be added or removed during a run. Force and torque on each wall
// (torque about `ref`) are summed every step. A wall may translate rigidly at a constant
// velocity (Simulation::set_wall_velocity): its point/lo/hi/ref move every step and its contacts
// see that velocity as the partner's.
#include <algorithm>
#include <cmath>
#include <string>

#include "bb/engine/vec3.hpp"

namespace bb::engine {

struct Wall {
    enum class Kind { Plane, Box };
    Kind kind = Kind::Plane;
    Vec3 point, normal;  // plane: a point on it and the unit normal
    Vec3 lo, hi;         // box: corners
    Vec3 ref;            // torque reference point (plane point / box centre)
    int material = 0;
    std::string tag;
    int ledger_class = 0;  // 1.. by tag (0 is particle–particle)
    bool active = true;
    Vec3 velocity;  // rigid translation (m/s); zero for a fixed wall
    Vec3 moved;     // displacement since the last neighbour build (the skin check)
    bool moving() const { return velocity.x != 0 || velocity.y != 0 || velocity.z != 0; }
    // Moves the wall rigidly by d.
    void translate(const Vec3& d) {
        point += d;
        lo += d;
        hi += d;
        ref += d;
        moved += d;
    }
    // How far the wall has moved towards or away from the particles since the last build: a
    // plane's motion within its own plane changes no gap.
    double moved_distance() const {
        return kind == Kind::Plane ? std::fabs(dot(moved, normal)) : norm(moved);
    }
};

// What the particles did to a wall in the last force evaluation.
struct WallLoad {
    Vec3 force;   // total force on the wall (sum over its contacts)
    Vec3 torque;  // about the wall's ref point
};

// Signed distance from a sphere centre to the wall surface and the unit normal from the wall's
// closest point to the centre. Returns false when the centre is farther than `reach`.
inline bool wall_gap(const Wall& w, const Vec3& c, double reach, double& dist, Vec3& n) {
    if (w.kind == Wall::Kind::Plane) {
        dist = dot(c - w.point, w.normal);
        n = w.normal;
        return dist < reach;
    }
    const Vec3 q{std::clamp(c.x, w.lo.x, w.hi.x), std::clamp(c.y, w.lo.y, w.hi.y),
                 std::clamp(c.z, w.lo.z, w.hi.z)};
    const Vec3 d = c - q;
    const double d2 = dot(d, d);
    if (d2 > 0) {
        if (d2 >= reach * reach) return false;
        dist = std::sqrt(d2);
        n = d * (1.0 / dist);
        return true;
    }
    // Centre inside the box (deep penetration): push out through the nearest face.
    const double gaps[6] = {c.x - w.lo.x, w.hi.x - c.x, c.y - w.lo.y,
                            w.hi.y - c.y, c.z - w.lo.z, w.hi.z - c.z};
    int k = 0;
    for (int i = 1; i < 6; ++i)
        if (gaps[i] < gaps[k]) k = i;
    const Vec3 normals[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
    n = normals[k];
    dist = -gaps[k];
    return true;
}

}  // namespace bb::engine
