// Axisymmetric punch-through of a rubble layer by a round indentor (x = r,
// y = z): a layer of thickness h = 2.5 m (the demo keel's) out to radius
// R = 5 m below a rigid consolidated layer (its underside y = 0), pushed by
// a round indentor of radius r_I = 1 m (the demo's indentor width 2 m as a
// diameter) from the axis. The outer side and the bottom are free. Sizes
// graded towards the indentor's edge.
h = 2.5;
R = 5.0;
ri = 1.0;
f = 1.0; // scales every size
lc_edge = 0.05 * f;
lc_mid = 0.2 * f;
lc_far = 0.5 * f;
Point(1) = {0, -h, 0, lc_mid};
Point(2) = {R, -h, 0, lc_far};
Point(3) = {R, 0, 0, lc_far};
Point(4) = {ri, 0, 0, lc_edge};
Point(5) = {0, 0, 0, lc_mid};
Line(1) = {1, 2}; // bottom
Line(2) = {2, 3}; // outer side
Line(3) = {3, 4}; // cover
Line(4) = {4, 5}; // indentor
Line(5) = {5, 1}; // axis
Curve Loop(1) = {1, 2, 3, 4, 5};
Plane Surface(1) = {1};
Physical Surface("block:rubble") = {1};
Physical Curve("boundary:bottom") = {1};
Physical Curve("boundary:side") = {2};
Physical Curve("boundary:cover") = {3};
Physical Curve("boundary:indentor") = {4};
Physical Curve("boundary:axis") = {5};
