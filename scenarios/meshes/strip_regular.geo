// A strip L x b in z = 0 meshed as a regular grid: nx x ny cells, each cut along the same diagonal
// (gmsh's transfinite "Right" arrangement), the regular patch on which the mid-edge curvature of the
// shell element is consistent (docs/fem.md). Physical curves (node groups): x0, x1, y0, y1.
// Defaults: L = 12, b = 1, 48 x 4 cells (element size 0.25); override with gmsh -setnumber.
If (!Exists(L))
  L = 12.0;
EndIf
If (!Exists(b))
  b = 1.0;
EndIf
If (!Exists(nx))
  nx = 48;
EndIf
If (!Exists(ny))
  ny = 4;
EndIf
Point(1) = {0, 0, 0};
Point(2) = {L, 0, 0};
Point(3) = {L, b, 0};
Point(4) = {0, b, 0};
Line(1) = {1, 2};  // y = 0
Line(2) = {2, 3};  // x = L
Line(3) = {3, 4};  // y = b
Line(4) = {4, 1};  // x = 0
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 3} = nx + 1;
Transfinite Curve{2, 4} = ny + 1;
Transfinite Surface{1} = {1, 2, 3, 4} Right;
Physical Curve("y0") = {1};
Physical Curve("x1") = {2};
Physical Curve("y1") = {3};
Physical Curve("x0") = {4};
Physical Surface("strip") = {1};
