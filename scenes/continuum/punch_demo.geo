// Continuum version of the embedded default scene's demo punch-through keel
// (`rubble builtins`, scene "default"): rubble of thickness h = keel.depth =
// 2.5 m and width w = keel.width = 10 m, 0 <= x <= w, -h <= y <= 0, below the
// consolidated layer (its underside is the top y = 0 of this domain), with
// the indentor section (keel.indentor_width = 2 m) in the middle. The sides
// and the bottom are free, as the discrete keel's are. Sizes graded towards
// the indentor's corners, where the displacement jumps. The thicker and
// thinner keels of the back-analysis (validation/discrete_vs_continuum) are
// punch_demo_h1.5.geo and punch_demo_h3.5.geo: the same script with h set.
h = 2.5;
w = 10.0;
wi = 2.0;
f = 1.0; // scales every size (tests use coarser meshes)
lc_corner = 0.05 * f;
lc_mid = 0.2 * f;
lc_far = 0.5 * f;
Point(1) = {0, -h, 0, lc_far};
Point(2) = {w, -h, 0, lc_far};
Point(3) = {w, 0, 0, lc_far};
Point(4) = {(w + wi) / 2, 0, 0, lc_corner};
Point(5) = {(w - wi) / 2, 0, 0, lc_corner};
Point(6) = {0, 0, 0, lc_far};
Point(7) = {w / 2, -h, 0, lc_mid};
Line(1) = {1, 7};  // bottom
Line(2) = {7, 2};  // bottom
Line(3) = {2, 3};  // right side
Line(4) = {3, 4};  // cover (the consolidated layer)
Line(5) = {4, 5};  // indentor
Line(6) = {5, 6};  // cover
Line(7) = {6, 1};  // left side
Curve Loop(1) = {1, 2, 3, 4, 5, 6, 7};
Plane Surface(1) = {1};
Physical Surface("block:rubble") = {1};
Physical Curve("boundary:bottom") = {1, 2};
Physical Curve("boundary:sides") = {3, 7};
Physical Curve("boundary:cover") = {4, 6};
Physical Curve("boundary:indentor") = {5};
