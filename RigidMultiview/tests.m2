-- tests.m2: fast TEST blocks (each in a fresh M2 process).  n = 3 and beyond run in the driver.

-- cameras: seeded, general position, focal points, epipoles
TEST ///
A = randomCameras(4, RandomSeed => 11);
assert(A == randomCameras(4, RandomSeed => 11));
assert(A != randomCameras(4, RandomSeed => 12));
assert(isGeneralPosition A and all(A, a -> rank a == 3 and numrows a == 3 and numcols a == 4));
F = focalPoints A;
assert all(#A, i -> A#i * F#i == 0);
assert(epipole(A, 1, 2) == A#0 * F#1);
B = {matrix{{1,0,0,0},{0,1,0,0},{0,0,1,0}}, matrix{{0,1,0,0},{0,0,1,0},{0,0,0,1}},
     matrix{{1,0,0,0},{0,0,1,0},{0,0,0,1}}, matrix{{1,0,0,1},{0,1,0,1},{0,0,1,1}}};
assert isGeneralPosition B;
-- focal points e_4, e_1 and e_1 + e_4: three collinear
C = {matrix{{1,0,0,0},{0,1,0,0},{0,0,1,0}}, matrix{{0,1,0,0},{0,0,1,0},{0,0,0,1}}, matrix{{1,0,0,-1},{0,1,0,0},{0,0,1,0}}};
assert(not isGeneralPosition C);
Ap = randomCameras(3, RandomSeed => 5, CoefficientRing => ZZ/101);
assert(ring first Ap === ZZ/101 and isGeneralPosition Ap);
///

-- the multiview ideal: C(n,2) bilinear and C(n,3) trilinear minimal generators, n = 2..5,
-- containing det B^{jk}; equal to the kernel of the multiview map
TEST ///
for n from 2 to 5 do (
    A := randomCameras(n, RandomSeed => n, CoefficientRing => ZZ/32003);
    I := multiviewIdeal A;
    assert(tally apply(flatten entries gens I, g -> sum degree g) === tally join(binomial(n,2):2, binomial(n,3):3));
    U := pointMatrices ring I;
    assert all(subsets(toList(1..n), 2), p -> det triangulationMatrix(A, p#0, p#1, U) % I == 0);
    assert(codim I == 2 * n - 3));
A = randomCameras(3, RandomSeed => 1, CoefficientRing => ZZ/32003);
I = multiviewIdeal A;
S = ring I; kk = coefficientRing S;
T = kk[x_0..x_3, t_1..t_3];
phi = map(T, S, flatten apply(3, i -> flatten entries(t_(i+1) * sub(A#i, T) * transpose matrix{{x_0,x_1,x_2,x_3}})));
assert(ker phi == I);
///

-- triangulation: the Cramer points recover the world point
TEST ///
A = randomCameras(3, RandomSeed => 4);
X = transpose matrix{{2,-1,3,1}};
S = multiviewRing 3; U = pointMatrices S;
point = map(QQ, S, flatten apply(3, i -> flatten entries(A#i * X)));
for p in subsets({1,2,3}, 2) do for i from 1 to 6 do (
    Y := point cramerPoint(triangulationMatrix(A, p#0, p#1, U), i);
    assert(rank(sub(Y, QQ) | sub(X, QQ)) == 1 and Y != 0));
///

-- Proposition 1 and Corollary 2 for several seeds: 11 generators, degrees (1100), (0011),
-- nine (2222); the sparse normal form equals plain elimination; Corollary 2's nine octics
-- with I_A(u) + I_A(v) generate J_A
TEST ///
debug RigidMultiview;
for s in {1, 2, 3} do (
    A := randomCameras(2, RandomSeed => s, CoefficientRing => ZZ/32003);
    J := rigidMultiviewIdeal A;
    assert(tally degrees J === tally({{1,1,0,0}, {0,0,1,1}} | toList(9:{2,2,2,2})));
    assert(J == rigidMultiviewIdeal(A, Strategy => "Eliminate"));
    O := octicGenerators A;
    assert(#O == 9);
    assert(J == multiviewSquare A + ideal O));
///

-- over QQ the same, and the multidegree printed after Proposition 1
TEST ///
A = randomCameras(2, RandomSeed => 1);
J = rigidMultiviewIdeal A;
assert(tally degrees J === tally({{1,1,0,0}, {0,0,1,1}} | toList(9:{2,2,2,2})));
M = multidegree J;
t = gens ring M;
-- 2u1^2v1 + 2u1u2v1 + 2u2^2v1 + ... + 2u2v2^2, the twelve terms printed after Proposition 1
assert(M == 2 * ((t#0^2 + t#0*t#1 + t#1^2) * (t#2 + t#3) + (t#0 + t#1) * (t#2^2 + t#2*t#3 + t#3^2)));
assert(codim J == 3);
///

-- the normalized coordinates have the same invariants; the change of coordinates is exact
TEST ///
debug RigidMultiview;
kk = ZZ/32003;
A = randomCameras(2, RandomSeed => 9, CoefficientRing => kk);
J = rigidMultiviewIdeal A;
Jn = rigidMultiviewIdeal(A, ImageCoordinates => "Normalized");
assert(tally degrees J === tally degrees Jn);
(N, M, Ap) = sparseNormalForm A;
assert all(2, i -> M#i * A#i * N == Ap#i);
assert(ideal changeImageCoordinates(gens Jn, M | M) == J);
R = ring J;
F = matrix{{random({2,1,0,1}, R)}};
Ms = apply(4, i -> random(kk^3, kk^3));
assert(changeImageCoordinates(F, Ms) == (map(R, R, flatten apply(4, b -> flatten entries(Ms#b * transpose matrix{apply(3, j -> R_(3*b+j))})))) F);
///

-- Theorem 10: another irreducible bihomogeneous constraint; the octics of Theorem 7 vanish
TEST ///
A = randomCameras(2, RandomSeed => 5, CoefficientRing => ZZ/32003);
T = ZZ/32003[a_0..a_3, b_0..b_3];
Q = a_0*b_3 - a_3*b_0 + 2*(a_1*b_3 - a_3*b_1) + 3*(a_2*b_3 - a_3*b_2) + a_3*b_3;
J = rigidMultiviewIdeal(A, Constraint => Q);
assert(dim J == 5 + 4);  -- a 5-dimensional subvariety of (P^2)^4, affine cone dimension 9
assert all(octicGenerators(A, Constraint => Q), g -> g % J == 0);
assert(J == rigidMultiviewIdeal(A, Constraint => Q, Strategy => "Eliminate"));
///

-- Conjecture 6's formula and the symmetry classes
TEST ///
assert(apply(2..7, conjecturedGeneratorCount) == (11, 177, 1176, 4940, 15695, 41321));
C = multidegreeClasses {{1,1,0,0,0,0}, {0,1,1,0,0,0}, {1,0,1,0,0,0}, {0,0,0,1,1,0}, {0,0,0,1,0,1}, {0,0,0,0,1,1},
    {2,2,0,2,2,0}, {2,2,0,2,0,2}};
assert(instance(C, MultidegreeClasses) and toString C == "(110000):1 (220220):1");
assert((C#0)#"orbit" == 6 and (C#0)#"constant" and (C#0)#"total" == 6);
assert((C#1)#"orbit" == 9 and not (C#1)#"constant");
///

-- bad input
TEST ///
fails = f -> try (f(); false) else true;
A = randomCameras(2, RandomSeed => 1);
assert fails(() -> randomCameras 1);
assert fails(() -> rigidMultiviewIdeal {A#0});
assert fails(() -> rigidMultiviewIdeal {A#0, matrix{{1,2,3},{4,5,6},{7,8,9}}});
assert fails(() -> rigidMultiviewIdeal {A#0, matrix{{1,0,0,0},{1,0,0,0},{0,0,1,0}}});
assert fails(() -> rigidMultiviewIdeal {A#0, A#0});
assert fails(() -> rigidMultiviewIdeal {A#0, sub(A#1, ZZ/101)});
assert fails(() -> rigidMultiviewIdeal(A, Strategy => "Magic"));
T = QQ[a_0..a_3, b_0..b_3];
assert fails(() -> rigidMultiviewIdeal(A, Constraint => a_0 + b_0));
assert fails(() -> rigidMultiviewIdeal(A, Constraint => (a_0*b_0) * (a_1*b_1)));
assert fails(() -> rigidMultiviewIdeal(A, Constraint => a_0*b_0 + a_1));
assert fails(() -> sixteenOctics A);
///

-- Section 4: the determinants (10) vanish exactly on coplanar points; the triangle constraints;
-- the image of a plane under two cameras (the graph of a homography) has dimension 2
TEST ///
fails = f -> try (f(); false) else true;
kk = ZZ/32003;
A = randomCameras(2, RandomSeed => 2, CoefficientRing => kk);
D = coplanarDeterminants A;
assert(#D == 16);
R = ring first D;
images = P -> map(kk, R, flatten flatten apply(4, p -> apply(2, i -> flatten entries(A#i * P#p))));
coplanar = apply({{1,2,0,1}, {3,-1,0,1}, {0,5,0,2}, {7,1,0,3}}, x -> transpose matrix{apply(x, c -> c_kk)});
general = apply({{1,2,3,1}, {3,-1,0,1}, {0,5,0,2}, {7,1,0,3}}, x -> transpose matrix{apply(x, c -> c_kk)});
assert all(D, d -> (images coplanar) d == 0);
assert any(D, d -> (images general) d != 0);
C = triangleConstraints {1, 1, 2};
W = ring first C;
assert all(C, q -> sub(q, {W_0 => 0, W_1 => 0, W_2 => 0, W_3 => 1, W_4 => 1, W_5 => 0, W_6 => 0, W_7 => 1,
        W_8 => 0, W_9 => 1, W_10 => 0, W_11 => 1}) == 0);
T = kk[x_0..x_3];
K = multiPointIdeal(A, {x_0 + 2*x_1 - x_3});
assert(dim K - 2 == 2);
-- the graph of a homography: the three bilinear 2x2 minors of (H u | v)
assert(tally degrees K === tally {{1,1}, {1,1}, {1,1}});
-- the sparse normal form (default) and the elimination with the cameras as given agree
assert(K == multiPointIdeal(A, {x_0 + 2*x_1 - x_3}, Strategy => "Eliminate"));
assert(tally degrees multiPointIdeal(A, {x_0 + 2*x_1 - x_3}, ImageCoordinates => "Normalized") === tally degrees K);
assert fails(() -> multiPointIdeal(A, {x_0}, Strategy => "Fast"));
assert fails(() -> multiPointIdeal(A, {x_0}, Strategy => "TwoStage"));  -- rigidMultiviewIdeal's only
assert fails(() -> multiPointIdeal(A, {x_0}, ImageCoordinates => "Other"));
-- (10) in the normalized coordinates: F(w) becomes F(M^-1 w') with w' = M_i A_i X = A'_i N^-1 X,
-- and for two cameras A'_1, A'_2 drop the coordinates 0 and 1 (their focal points are e_0, e_1)
Dn = coplanarDeterminants(A, ImageCoordinates => "Normalized");
Ap = {map(kk^3, kk^4, {{0,1,0,0}, {0,0,1,0}, {0,0,0,1}}), map(kk^3, kk^4, {{1,0,0,0}, {0,0,1,0}, {0,0,0,1}})};
imagesp = P -> map(kk, R, flatten flatten apply(4, p -> apply(2, i -> flatten entries(Ap#i * P#p))));
assert(#Dn == 16 and all(Dn, d -> (imagesp coplanar) d == 0) and any(Dn, d -> (imagesp general) d != 0));
assert fails(() -> coplanarDeterminants(A, ImageCoordinates => "Other"));
///

-- Theorem 7 by computation: n = 2 (power 1 = Corollary 2) and n = 3 (squares suffice; with
-- MaxPower 1 the certificate must fail, since the octics do not generate J_A); bad input
TEST ///
A = randomCameras(2, RandomSeed => 2, CoefficientRing => ZZ/32003);
c = radicalCertificate A;
assert(c#"certified" and c#"power" == 1 and c#"generators" == 9);
c = radicalCertificate(A, Strategy => "Saturation");
assert(c#"certified" and c#"saturationEqualsJ" and c#"missing" == 0 and c#"strategy" == "Saturation");
assert(try (radicalCertificate(A, Strategy => "Roots"); false) else true);
A = randomCameras(3, RandomSeed => 1, CoefficientRing => ZZ/32003);
c = radicalCertificate(A, MaxPower => 1);
assert(c#"contained" and not c#"certified" and c#"power" === null and c#"missing" > 0);
c = radicalCertificate A;
assert(c#"certified" and c#"power" == 2 and c#"generators" == 81);
assert(try (radicalCertificate(A, Generators => "All"); false) else true);
assert(try (radicalCertificate(A, MaxPower => 0); false) else true);
A2 = randomCameras(2, RandomSeed => 2, CoefficientRing => ZZ/32003);
assert(try (radicalCertificate(A2, Generators => "Sixteen"); false) else true);
///

-- groebnerFanDegrees: a universal Groebner basis through gfan, with and without a symmetry
-- (the two must agree); bad symmetries and a non-homogeneous ideal are refused
TEST ///
S = ZZ/32003[x_1,x_2,y_1,y_2, Degrees => {{1,0},{1,0},{0,1},{0,1}}];
K = ideal(x_1*y_1 + x_2*y_2, x_1^2*y_2 - x_2^2*y_1);
U = groebnerFanDegrees K;
assert(U#"bases" == 10 and U#"leadingMonomials" == 34);
assert(U#"degrees" == {{1,1}, {2,1}, {2,2}, {2,3}, {3,1}});
V = groebnerFanDegrees(K, Symmetry => {{1,0,3,2}});
assert(V#"bases" == 5 and V#"groupOrder" == 2 and V#"degrees" == U#"degrees");
assert(isSubset(apply(flatten entries gens gb K, degree), U#"degrees"));
assert(try (groebnerFanDegrees(K, Symmetry => {{1,0,2,3}}); false) else true);
assert(try (groebnerFanDegrees(K, Symmetry => {{1,1,2,3}}); false) else true);
assert(try (groebnerFanDegrees ideal(x_1^2 - x_2); false) else true);
assert(try (groebnerFanDegrees ideal((GF 4)[z]_0); false) else true);
///

-- imageDimension (Corollary 13): a triangle (1,1,1) has a 6-dimensional image; with (11),
-- (1,1,4), two 6-dimensional components over ZZ/32009; a plane in P^3 has a 2-dimensional
-- image; bad input
TEST ///
kk = ZZ/32009;
A = randomCameras(2, RandomSeed => 1, CoefficientRing => kk);
c = imageDimension(A, triangleConstraints({1,1,1}, CoefficientRing => kk));
assert(#c == 1 and (first c)#"certified" and (first c)#"rank" == 6);
c = imageDimension(A, triangleConstraints({1,1,4}, CoefficientRing => kk));
assert(apply(c, x -> (x#"componentDim", x#"rank")) == {(6,6), (6,6)});
W = kk[X_0..X_3];
c = imageDimension(A, {X_0 + 2*X_1 - X_3});
assert(#c == 1 and (first c)#"rank" == 2);
assert(try (imageDimension(randomCameras(2, RandomSeed => 1), {X_0}); false) else true);
assert(try (imageDimension(A, {}); false) else true);
assert(try (imageDimension(A, {(kk[p,q,r])_0}); false) else true);
assert(try (imageDimension(A, {(ring X_0)_0 * 0 + X_0, (kk[y])_0}); false) else true);
///

-- (7): 441 distinct polynomials T(B_i, B_j, C_k, C_l) spanning 126 dimensions, 9 modulo
-- I_A(u) + I_A(v); on the diagonal they are Q(B_i, C_k)
TEST ///
debug RigidMultiview;
A = randomCameras(2, RandomSeed => 3, CoefficientRing => ZZ/32003);
P = tensorOctics A;
assert(#P == 441 and #unique P == 441 and all(P, f -> degree f == {2,2,2,2}));
assert(rank last coefficients matrix{P} == 126);
assert(rank last coefficients(matrix{P} % multiviewSquare A) == 9);
ij = select(toList((0,0)..(5,5)), p -> p#0 <= p#1);
O = octicGenerators(A, Rows => {1,2,3,4,5,6});
assert(O == flatten apply(6, i -> apply(6, k -> P#(21 * position(ij, p -> p == (i,i)) + position(ij, p -> p == (k,k))))));
assert(try (tensorOctics randomCameras(3, RandomSeed => 1, CoefficientRing => ZZ/32003); false) else true);
///

-- the cover of Corollary 9's proof: B_1^12, B_2^12, B_1^13, B_2^13 never vanish together on V_A
-- (n = 3); two of them do (Lemma 8's epipoles); n = 2: no choice covers the epipole pair
TEST ///
A = randomCameras(3, RandomSeed => 1, CoefficientRing => ZZ/32003);
assert triangulationCover A;
assert not triangulationCover(A, CramerPoints => {(1,2,1), (1,2,2)});
A2 = randomCameras(2, RandomSeed => 1, CoefficientRing => ZZ/32003);
assert not triangulationCover(A2, CramerPoints => toList apply(1..6, i -> (1,2,i)));
assert(try (triangulationCover(A, CramerPoints => {(1,1,1)}); false) else true);
///

-- interpolation: dimensions and generator counts of graded pieces (n = 2: the bilinear form,
-- no relation between u_1 and v_1, nothing new in degree (2,1,2,1)); the class enumeration
-- (orbit sizes add up to the number of multidegrees involving every camera); bad input
TEST ///
A = randomCameras(2, RandomSeed => 3, CoefficientRing => ZZ/32003);
c = rigidGeneratorCount(A, {1,1,0,0}, RandomSeed => 1);
assert(c#"dim" == 1 and c#"generators" == 1 and c#"monomials" == 9);
assert((rigidGeneratorCount(A, {1,0,1,0}, RandomSeed => 1))#"dim" == 0);
c = rigidGeneratorCount(A, {2,1,2,1}, RandomSeed => 1);
assert(c#"dim" == 99 and c#"generators" == 0);
-- the dimension is the codimension of the degree-d part of R/J_A, as elimination gives it
J = rigidMultiviewIdeal A;
assert(c#"dim" == c#"monomials" - hilbertFunction({2,1,2,1}, J));
C = fullSupportOrbits(3, 3);
assert(C === {({1,1,1,0,0,0}, 2), ({1,1,0,0,0,1}, 6)});
assert(sum(fullSupportOrbits(3, 5), last) == #select(compositions(6, 5), d -> all(3, i -> d#i + d#(3 + i) > 0)));
fails = f -> try (f(); false) else true;
assert fails(() -> rigidGeneratorCount(A, {1,1,0}));
assert fails(() -> rigidGeneratorCount(A, {1,-1,0,0}));
assert fails(() -> rigidGeneratorCount(A, {1,1,0,0}, Margin => 0));
assert fails(() -> rigidGeneratorCount(randomCameras(2, RandomSeed => 1), {1,1,0,0}));
assert fails(() -> rigidGeneratorCount(randomCameras(2, RandomSeed => 1, CoefficientRing => ZZ/101), {1,1,0,0}));
assert fails(() -> fullSupportOrbits(0, 2));
///

-- the default two-stage elimination agrees with the one-stage one (n = 3, no focal point in the
-- chart) and with the cameras as given (n = 2, also for another constraint, Theorem 10)
TEST ///
kk = ZZ/32003;
A = randomCameras(3, RandomSeed => 2, CoefficientRing => kk);
J = rigidMultiviewIdeal(A, ImageCoordinates => "Normalized");
assert(numgens J == 177 and J == rigidMultiviewIdeal(A, ImageCoordinates => "Normalized", Strategy => "Sparse"));
B = randomCameras(2, RandomSeed => 4, CoefficientRing => kk);
T = kk[x_0..x_3, y_0..y_3];
Q = x_0*y_3 - x_3*y_0 + 2*(x_1*y_3 - x_3*y_1) + 3*(x_2*y_3 - x_3*y_2) + x_3*y_3;
assert(rigidMultiviewIdeal(B, Constraint => Q) == rigidMultiviewIdeal(B, Constraint => Q, Strategy => "Eliminate"));
assert(try (rigidMultiviewIdeal(B, Strategy => "ThreeStage"); false) else true);
///

-- bayerSaturate (the two-stage strategy's saturation for n >= 4) equals saturate, also where
-- basis elements are divisible by the last variable
TEST ///
debug RigidMultiview;
S = ZZ/32003[a, b, c, d];
I = ideal(a*d - b*c, b*d^2, c^3);
E = gens gb I;
assert(any(flatten entries E, g -> g % d == 0));
assert(ideal bayerSaturate(E, d) == saturate(I, d) and saturate(I, d) != I);
I = ideal(a*d - b*c, b*d^2 - c^3, a * d^3);
assert(ideal bayerSaturate(gens gb I, d) == saturate(I, d));
///

-- Strategy "Triples" (pairs of camera triples, certified) agrees with "TwoStage" for n = 3, and
-- the certificate refuses a candidate with a generator missing
TEST ///
debug RigidMultiview;
kk = ZZ/32003;
A = randomCameras(3, RandomSeed => 4, CoefficientRing => kk);
J = rigidMultiviewIdeal(A, Strategy => "Triples", ImageCoordinates => "Normalized");
assert(numgens J == 177 and isHomogeneous J and J == rigidMultiviewIdeal(A, ImageCoordinates => "Normalized"));
(N, M, Ap) = sparseNormalForm A;
Q = distanceConstraint(1, CoefficientRing => kk);
g = flatten entries gens J;
(ok, mg, checks, cd) = rigidCertificate(A, N, Ap, Q, gens J, ring J, s -> null);
assert(ok and #checks == 3 and ideal mg == J and cd == 7);
assert(J.cache#"rigidCertificate"#"codim" == 7 and all(J.cache#"rigidCertificate"#"checks", c -> c#1));
JO = rigidMultiviewIdeal(A, Strategy => "Triples");
assert(JO.cache#"rigidCertificate" === J.cache#"rigidCertificate");
(ok, mg, checks, cd) = rigidCertificate(A, N, Ap, Q, matrix{drop(g, {#g - 1, #g - 1})}, ring J, s -> null);
assert(not ok);
///

-- over QQ the certificate's bases are by gb (MathicGB takes only ZZ/p), the check Hilbert-driven
TEST ///
A = randomCameras(3, RandomSeed => 4);
J = rigidMultiviewIdeal(A, Strategy => "Triples", ImageCoordinates => "Normalized");
assert(coefficientRing ring J === QQ and numgens J == 177);
assert(J.cache#"rigidCertificate"#"codim" == 7 and #J.cache#"rigidCertificate"#"checks" == 3);
assert(all(J.cache#"rigidCertificate"#"checks", c -> c#1));
///

-- a constraint over QQ with cameras over ZZ/p (the recommended setting): its denominators are
-- cleared and it is reduced mod p, in rigidMultiviewIdeal and octicGenerators alike
TEST ///
A = take(randomCameras(3, RandomSeed => 1, CoefficientRing => ZZ/32003), 2);
J = rigidMultiviewIdeal(A, Constraint => distanceConstraint 2);
assert(J == rigidMultiviewIdeal(A, Constraint => distanceConstraint(2, CoefficientRing => ZZ/32003)));
assert(J == rigidMultiviewIdeal(A, Constraint => (1/3) * distanceConstraint 2));
assert(J != rigidMultiviewIdeal A);
assert(numgens J == 11 and codim J == 3);
B = randomCameras(3, RandomSeed => 1, CoefficientRing => ZZ/32003);
O = octicGenerators(B, Constraint => distanceConstraint(7/2));
assert((O' = octicGenerators(B, Constraint => distanceConstraint(7/2, CoefficientRing => ZZ/32003)); #O == #O' and all(O, O', (a, b) -> a * leadCoefficient b == b * leadCoefficient a and a != 0)));
///

-- the result tables keep their last entries only (first in, first out)
TEST ///
debug RigidMultiview
C = boundedCache 2;
assert(cacheLookup(C, 1, () -> 10) == 10);
cacheLookup(C, 2, () -> 20); cacheLookup(C, 3, () -> 30);
assert(not (C#"values")#?1 and (C#"values")#?2 and (C#"values")#?3);
assert(cacheLookup(C, 3, () -> error "recomputed") == 30);
assert(cacheLookup(C, 1, () -> 11) == 11 and not (C#"values")#?2);
///
