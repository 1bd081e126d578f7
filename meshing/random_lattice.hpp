#pragma once
// Random lattice of the discrete-element solver (Tallinen & Mahadevan, PRL 2011: "random lattice,
// average area h^2 per site, six neighbours on average").
//
// Algorithm (make_random_lattice and make_random_lattice_in_mesh share it):
//  1. Boundary sites. The boundary of the sheet is split at its corners into straight (or, for a
//     user's mesh, polygonal) pieces; each piece of length l gets n = round(l / (s_b h)) equal
//     segments (s_b = boundary_spacing, n reduced so that segments stay >= min_spacing*h), and a
//     site at every segment end. Edges are therefore straight rows of sites with spacing ~ h,
//     so clamps and loads are well defined. Boundary sites carry the edge:: bits of their edge.
//  2. Interior sites by random sequential addition (RSA; Widom 1966, Feder 1980): candidates
//     uniform in the bounding box are accepted when inside the domain, at distance >= d_min =
//     min_spacing*h from every accepted site, and at distance >= c_s from every boundary segment
//     s, c_s = max(boundary_clearance*h, |s|/2). The last condition puts every interior site
//     outside the diametral disc of every boundary segment, so each boundary segment is an edge
//     of the Delaunay triangulation (Gabriel property) and the triangle on it has an angle
//     <= 90 degrees opposite the boundary (its circumcentre lies inside the sheet).
//     Number of interior sites: N_int = round((A - A_strips)/h^2 - N_b * boundary_site_area),
//     A = area of the material, A_strips = slit strips (step 5), N_b = number of boundary sites,
//     boundary_site_area = the mean Voronoi area of a boundary site in units of h^2, so that the
//     bulk has one site per h^2 (see LatticeOptions and "Density" below).
//     Random numbers: std::mt19937_64(seed), top 53 bits mapped to [0,1) (no standard
//     distribution is used), so a seed gives the same lattice on every machine and compiler
//     (positions and topology bit-identical, barring a distance test that ties within one ulp).
//     Range of min_spacing: RSA at number density 1/h^2 jams when the covered area fraction
//     pi d_min^2 / (4 h^2) reaches 0.547 (Hinrichsen, Feder, Jossang, J. Stat. Phys. 44, 793
//     (1986)), i.e. at d_min = 0.834 h. Measured on a 400h x 200h sheet: 0.6-0.75 h take the same
//     time (~1 s for 80 000 sites), 0.8 h about 1.6x longer, 0.82 h fails with the default
//     max_attempts_per_site (std::runtime_error). Use min_spacing <= 0.8.
//  3. Delaunay triangulation of all sites plus a frame of "ghost" points at distance >= 2h outside
//     the bounding box (so no sheet site lies on the convex hull and collinear boundary sites
//     cannot produce zero-area hull triangles), by gmsh::model::mesh::triangulate (gmsh 4.8,
//     Bowyer-Watson with robust predicates). Triangles are classified inside/outside by a flood
//     fill from the ghost triangles that flips parity when it crosses a boundary segment
//     (Shewchuk's Triangle does the same for holes and concavities); outside triangles (the ghost
//     frame, the notch, the slit slab, holes) are removed, zero-area triangles are dropped, and
//     the result is verified: every boundary segment is an edge with the sheet on its left, the
//     triangle areas sum to the area enclosed by the boundary rows, every site is used.
//     Bonds are the edges of the remaining triangles, so no bond crosses the notch or the slit.
//  4. Dual quantities (circumcentric dual = Voronoi diagram clipped to the triangulated domain).
//     For a triangle with vertices p_0..p_2 (CCW) and interior angle theta_k at p_k,
//       half-facet of the edge opposite p_k:  d_k = (L_k / 2) cot(theta_k)
//       (signed distance from the edge midpoint to the circumcentre),
//       area given to p_i:  (1/8) sum_{k != i} L_k^2 cot(theta_k)
//     (Meyer, Desbrun, Schroeder, Barr, "Discrete differential-geometry operators", VisMath 2002,
//     eq. 7). bond_dual_length is the sum of d over the (one or two) triangles of the bond and is
//     >= 0 for every bond of a Delaunay triangulation whose boundary triangles have their
//     circumcentre inside (step 2 guarantees both). Per triangle sum_k L_k d_k / 2 = area, hence
//       sum_bonds L_b * bond_dual_length_b / 2 = triangulated area,
//     and the site areas sum to the same area.
//  5. Notch and slit. A notch of width w >= max(d_min, 0.6 s_b h) is cut exactly: its faces are
//     boundary rows.
//     A slit (w = 0) or a notch narrower than max(d_min, 0.6 s_b h) is represented by two face
//     rows at y = notch_y +- s_f, s_f = max(w, d_min, 0.6 s_b h) / 2, joined at the tip
//     x = notch_length by one tip segment; the two rows are never bonded to each other except at
//     the tip. The strip of material of width t = s_f - w/2 between a face row and the true face
//     (the slit line y = notch_y for w = 0) belongs to the face sites: each face segment of
//     length l adds t*l/2 to the area of each of its two sites and t to its bond_dual_length.
//     Then site areas still sum to the material area L*W - notch_length*w, and
//       sum_bonds L_b * dual_b / 2 = L*W - 2*s_f*notch_length + t*notch_length
//     (the strip's boundary facets along the slit line carry the remaining t*notch_length).
//  6. Ordering. Sites are sorted by the Hilbert index of their cell in a grid of cell size h
//     (ties by generation order), so sites close in space are close in memory; bonds are (i < j)
//     sorted by (i, j); triangles are CCW, rotated to start at their smallest index, sorted.
//
// Cost: O(N log N) time, ~700 bytes per site peak memory. The 1280h x 320h sheet of the paper
// (411 232 sites, 1.23 M bonds) takes 3.2-3.3 s wall on one core of the project machine (Zen 5;
// 5-6 s while other jobs load both cores), about half of it in gmsh's triangulation; peak RSS
// 280 MB.
//
// Density. The bulk (edge_flags == 0) has mean site area h^2 (measured 0.9999 h^2); boundary
// sites of a straight edge own ~0.49 h^2 (half cells), so the total count is
// N = A/h^2 + ~0.51 N_b and A/N = h^2 (1 - ~0.5 N_b/N): 0.996 h^2 for the paper's sheet,
// 0.983 h^2 for 200h x 100h. Mean coordination of bulk sites: 6.00; bond lengths 0.7-2.7 h
// (mean 1.118 h) for min_spacing 0.7.
// Units: lengths as given (h = 1 for the non-dimensional model); areas in length^2.

#include "meshing/types.hpp"

#include <cstdint>

namespace tearlab::meshing {

struct LatticeOptions {
  // Minimum distance between any two sites, in units of h. Valid range (0, ~0.82]; see above.
  double min_spacing = 0.7;
  // Target spacing of boundary sites along edges, in units of h.
  double boundary_spacing = 1.0;
  // Minimum distance of an interior site from the boundary, in units of h (at least half the
  // length of every nearby boundary segment is enforced in addition).
  double boundary_clearance = 0.5;
  // Mean Voronoi area of a boundary site, in units of h^2, used to choose the number of interior
  // sites so that the bulk has one site per h^2: N_int = round((A - A_strips)/h^2 - N_b * this).
  // With the default spacing and clearance a boundary site of a straight edge owns 0.49-0.50 h^2
  // (measured on 200h x 100h and 1280h x 320h sheets). Set it to 1 to get N = round(A/h^2)
  // sites in total instead (the bulk is then denser by ~0.5 N_b/N).
  double boundary_site_area = 0.49;
  // RSA gives up after max_attempts_per_site * N_int candidates (std::runtime_error).
  double max_attempts_per_site = 200.0;
  // make_random_lattice_in_mesh: a boundary vertex of the mesh is a corner (kept as a site) when
  // the boundary turns there by more than this angle, in degrees, or its edge bits change.
  double corner_angle_deg = 20.0;
};

// Random lattice of the sheet `g` with site spacing h (mean area h^2 per bulk site).
//   g      : sheet geometry, lengths > 0; a notch must leave >= 2h of material on every side.
//   h      : lattice length scale [length], > 0.
//   seed   : any 64-bit value; the result is a pure function of (g, h, seed, opt).
// Returns a Lattice with N ~ A/h^2 sites (A = g.area()). Edge flags: sites on x = 0, x = L,
// y = -W/2, y = +W/2 get X0, X1, Y0, Y1 (corners two bits); sites of the notch/slit face rows and
// tip get NOTCH (the two sites at the notch mouth also X0).
// Throws std::invalid_argument for an invalid geometry, std::runtime_error if RSA cannot place
// the sites or the triangulation fails its checks.
Lattice make_random_lattice(const SheetGeometry& g, double h, std::uint64_t seed,
                            const LatticeOptions& opt = {});

// Random lattice filling the domain of a user's planar triangle mesh (nodes in z = 0).
// Boundary sites are placed along the mesh boundary loops (outer boundary and holes): the loops
// are split at corner vertices (turn > corner_angle_deg or a change of the edge bits) and each
// piece is resampled at spacing ~ boundary_spacing*h along its polyline; boundary sites take the
// edge bits common to the two nodes of the mesh edge they lie on (a corner: the node's bits),
// or edge::OTHER when that is 0, so edge_flags != 0 exactly on boundary sites.
// Interior sites fill the mesh's triangles as in make_random_lattice. Site areas sum to the area
// enclosed by the resampled boundary rows (equal to the mesh area when the boundary is straight
// between corners; on curved boundaries it misses the thin segments between chords and curve).
// Requirements: every boundary loop is a simple closed curve; distinct boundary parts are
// separated by more than ~0.6 h (a zero-width slit with duplicated nodes is not supported here;
// use make_random_lattice or a notch of finite width).
Lattice make_random_lattice_in_mesh(const TriMesh& domain, double h, std::uint64_t seed,
                                    const LatticeOptions& opt = {});

}  // namespace tearlab::meshing
