// Three 1 m x 0.5 m ice blocks stacked in running bond on a fixed floor,
// each resting on the one below (offsets 0.3 m and 0.1 m, centres of mass
// well inside their supports): scenes/stack.toml. Physical groups:
// docs/meshing.md. Keep the coincident points apart (gmsh merges them by
// default): shared lines would make the contacts bond facets.
Geometry.AutoCoherence = 0;
lc = DefineNumber[0.125, Name "Parameters/element size [m]"];

Point(1) = {-1, -0.25, 0, lc}; Point(2) = {2.5, -0.25, 0, lc};
Point(3) = {2.5, 0, 0, lc};    Point(4) = {-1, 0, 0, lc};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};

For k In {0 : 2}
  x0 = (k == 1) ? 0.3 : ((k == 2) ? 0.1 : 0);
  y0 = 0.5 * k;
  p = newp;
  Point(p) = {x0, y0, 0, lc};         Point(p + 1) = {x0 + 1, y0, 0, lc};
  Point(p + 2) = {x0 + 1, y0 + 0.5, 0, lc}; Point(p + 3) = {x0, y0 + 0.5, 0, lc};
  l = newl;
  Line(l) = {p, p + 1}; Line(l + 1) = {p + 1, p + 2};
  Line(l + 2) = {p + 2, p + 3}; Line(l + 3) = {p + 3, p};
  c = newll;
  Curve Loop(c) = {l, l + 1, l + 2, l + 3};
  s = news;
  Plane Surface(s) = {c};
  blocks[k] = s;
EndFor

Physical Surface("block:floor") = {1};
Physical Surface("block:ice") = {blocks[]};
Physical Curve("boundary:floor_top") = {3};
