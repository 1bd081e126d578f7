// Slit annular plate (Sze, Liu & Lo, Finite Elem. Anal. Des. 40 (2004) 1551, problem (iii)): the
// flat ring 6 <= r <= 10 in the plane z = 0, cut along the positive x axis. The slit's two edges
// are the physical curves "clamped" (at angle 0) and "loaded" (at angle 2 pi - 1e-6: a gap of
// 6e-6..1e-5, so that a probe at the loaded edge finds the loaded edge's node; negligible against
// the element size). Physical points: A = (6, 0) and B = (10, 0) of the loaded edge (the probes'
// points). Element size lc (0.5: within 0.74 % of the table with the shared gradient), gmsh's
// default 2-D algorithm (Frontal-Delaunay).
Ri = 6.0;
Ro = 10.0;
eps = 1e-6;
lc = 0.5;
Point(1) = {0, 0, 0, lc};
Point(2) = {Ri, 0, 0, lc};  // clamped edge, inner
Point(3) = {Ro, 0, 0, lc};  // clamped edge, outer
Point(4) = {0, Ro, 0, lc};
Point(5) = {-Ro, 0, 0, lc};
Point(6) = {0, -Ro, 0, lc};
Point(7) = {Ro * Cos(-eps), Ro * Sin(-eps), 0, lc};  // loaded edge, outer (B)
Point(8) = {Ri * Cos(-eps), Ri * Sin(-eps), 0, lc};  // loaded edge, inner (A)
Point(9) = {0, -Ri, 0, lc};
Point(10) = {-Ri, 0, 0, lc};
Point(11) = {0, Ri, 0, lc};
Line(1) = {2, 3};        // clamped
Circle(2) = {3, 1, 4};
Circle(3) = {4, 1, 5};
Circle(4) = {5, 1, 6};
Circle(5) = {6, 1, 7};
Line(6) = {7, 8};        // loaded
Circle(7) = {8, 1, 9};
Circle(8) = {9, 1, 10};
Circle(9) = {10, 1, 11};
Circle(10) = {11, 1, 2};
Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
Plane Surface(1) = {1};
Physical Curve("clamped") = {1};
Physical Curve("loaded") = {6};
Physical Curve("outer") = {2, 3, 4, 5};
Physical Curve("inner") = {7, 8, 9, 10};
Physical Point("A") = {8};
Physical Point("B") = {7};
Physical Surface("plate") = {1};
