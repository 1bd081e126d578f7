// Quarter of the hemisphere with an 18 degree hole (Sze, Liu & Lo, Finite Elem. Anal. Des. 40
// (2004) 1551, problem (iv); MacNeal & Harder 1985 for the linear version): radius 10, centre at
// the origin, azimuth 0 to 90 degrees, from the equator (z = 0) up to the hole at 18 degrees from
// the pole (z = 10 cos 18 deg).
// Physical groups (node groups of the scenario): points A = (10, 0, 0) and B = (0, 10, 0) (the
// load points), point zfix (the hole's end on the plane y = 0, where u_z is held); curves
// sym_y (the meridian in the plane y = 0), sym_x (the meridian in the plane x = 0), equator and
// hole (free edges); surface shell. gmsh's default 2-D algorithm (Frontal-Delaunay) on the sphere.
R = 10.0;
th = 18.0 * Pi / 180.0;
lc = 0.35;
Point(1) = {0, 0, 0, lc};                            // centre
Point(2) = {R, 0, 0, lc};                            // A
Point(3) = {0, R, 0, lc};                            // B
Point(4) = {0, R * Sin(th), R * Cos(th), lc};        // hole, plane x = 0
Point(5) = {R * Sin(th), 0, R * Cos(th), lc};        // hole, plane y = 0
Point(6) = {0, 0, R * Cos(th), lc};                  // centre of the hole's circle
Circle(1) = {2, 1, 3};  // equator
Circle(2) = {3, 1, 4};  // meridian x = 0
Circle(3) = {4, 6, 5};  // hole
Circle(4) = {5, 1, 2};  // meridian y = 0
Curve Loop(1) = {1, 2, 3, 4};
Surface(1) = {1} In Sphere {1};
Physical Point("A") = {2};
Physical Point("B") = {3};
Physical Point("zfix") = {5};
Physical Curve("equator") = {1};
Physical Curve("sym_x") = {2};
Physical Curve("hole") = {3};
Physical Curve("sym_y") = {4};
Physical Surface("shell") = {1};
