// Quarter of the Scordelis-Lo roof (MacNeal & Harder 1985): a cylindrical panel of radius 25,
// half-length 25 (x from the end diaphragm x = 0 to the mid-span symmetry plane x = 25), opening
// angle 40 degrees from the crown (y = 0, z = R) to the free edge. SI units (m).
// Physical curves (node groups of the scenario): diaphragm (x = 0), midspan (x = 25), crown
// (y = 0), free_edge (40 degrees). gmsh's default 2-D algorithm (Frontal-Delaunay).
R = 25.0;
L = 25.0;
phi = 40.0 * Pi / 180.0;
lc = 1.0;
Point(1) = {0, 0, 0, lc};                          // the axis at x = 0
Point(2) = {0, 0, R, lc};                          // crown, x = 0
Point(3) = {0, R * Sin(phi), R * Cos(phi), lc};    // free edge, x = 0
Point(4) = {L, 0, 0, lc};                          // the axis at x = L
Point(5) = {L, 0, R, lc};
Point(6) = {L, R * Sin(phi), R * Cos(phi), lc};
Circle(1) = {2, 1, 3};  // x = 0
Circle(2) = {5, 4, 6};  // x = L
Line(3) = {2, 5};       // crown
Line(4) = {3, 6};       // free edge
Curve Loop(1) = {1, 4, -2, -3};
// the surface through this loop interpolates between the two arcs along x: the exact cylinder
Surface(1) = {1};
Physical Curve("diaphragm") = {1};
Physical Curve("midspan") = {2};
Physical Curve("crown") = {3};
Physical Curve("free_edge") = {4};
Physical Surface("roof") = {1};
