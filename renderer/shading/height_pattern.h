// renderer/shading/height_pattern.h: procedural height fields with exact values and exact
// derivatives, and the conversion of a height gradient into a tangent-space normal.
//
// Height convention (docs/height-maps.md): h in [0, 1]; a relief of depth D puts the surface at
// P + (h - midlevel) * D * N. Patterns are defined on the uv square (uv in glTF's convention,
// v down the image) and repeat with period 1 unless stated otherwise.
#pragma once

#include <string>
#include <vector>

#include "renderer/math/math.h"

namespace relief {

/// A height value and its derivatives with respect to u and v (uv units).
struct HeightSample {
    float h = 0.0f;
    float dh_du = 0.0f;
    float dh_dv = 0.0f;
};

/// Running-bond bricks: `columns` x `rows` bricks across the uv square, every other row
/// shifted by half a brick. Bricks stand at height 1 - variation * r (r in [0, 1) per brick),
/// mortar lies at 0, and a bevel of width `bevel` (fraction of the brick height) rises from the
/// mortar along a smoothstep, so the field is C1 everywhere except at the mortar's edge.
struct BrickPattern {
    int columns = 4;
    int rows = 8;
    float mortar = 0.08f;  ///< mortar width as a fraction of a brick's height
    float bevel = 0.15f;   ///< bevel width as a fraction of a brick's height
    float variation = 0.2f;
    HeightSample eval(vec2 uv) const;
};

/// Cobblestones: a jittered `columns` x `rows` grid of stones (cells of a Voronoi diagram of one
/// jittered point per cell), each a low dome at height 1 - variation * r, separated by joints of
/// height 0 `joint` wide, with a smoothstep bevel `bevel` wide (all in cell units). Joint
/// distance is (F2 - F1) / 2 of the two nearest points, whose gradient is exact; tiles with
/// period 1 across the uv square.
struct CobblePattern {
    int columns = 8;
    int rows = 8;
    float joint = 0.08f;
    float bevel = 0.12f;
    float dome = 0.6f;  ///< the dome's fall from centre to rim: h *= 1 - dome r^2
    float variation = 0.25f;
    HeightSample eval(vec2 uv) const;
};

/// Golf-ball dimples on a unit sphere, as a function of the unit direction d from the centre:
/// `count` spherical-cap dimples at a Fibonacci lattice of centres, each of angular radius
/// `radius` (radians) with a parabolic profile, h = 1 outside the dimples and 0 at their
/// centres. eval() returns the height and its gradient on the sphere (tangent to it).
struct DimplePattern {
    int count = 320;
    float radius = 0.11f;
    DimplePattern() = default;
    DimplePattern(int count, float radius);
    float eval(const vec3& d, vec3& gradient) const;
    /// The dimple centres (unit vectors, heights y falling with the index).
    const std::vector<vec3>& centres() const { return m_centres; }

  private:
    std::vector<vec3> m_centres;
};

/// The tangent-space unit normal (glTF/OpenGL convention: x along +u, y "up" = towards -v,
/// z out of the surface) of a relief of depth `depth` whose uv square spans `extent` world units,
/// from the height gradient in uv units: normalize(-D/Lu dh/du, +D/Lv dh/dv, 1).
vec3 tangent_normal_from_gradient(float dh_du, float dh_dv, float depth, vec2 extent);

}  // namespace relief
