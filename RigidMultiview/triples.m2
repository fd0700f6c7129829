-- triples.m2: Strategy "Triples" of rigidMultiviewIdeal -- J_A from pairs of camera triples
-- (Conjecture 6: the minimal generators come from two triples), with a certificate that the
-- ideal so obtained is all of J_A.
--
-- Candidate.  For triples S, T of cameras, J_(S,T) = J_A cap k[u_S, v_T] is computed by two
-- stages as in "TwoStage", with the world coordinates changed so that the focal points of T lie
-- at Y_3 = 0 (so no focal point of a v-camera is in the chart and no saturation is needed) and
-- the image coordinates those of the normal form of A (no change of coordinates back).  Every
-- polynomial so found lies in J_A whatever the chart does, so the sum J' of the J_(S,T) is
-- contained in J_A.  For a constraint with Q(X,Y) = Q(Y,X) only S <= T is computed and the rest
-- is obtained by exchanging u and v.
--
-- The certificate that J' = J_A (nonzerodivisor checks and one ideal membership) and why it
-- suffices: the documentation node "rigid multiview strategies".

-- J_(S,T), contained in J_A, in the normal form's image coordinates, as a matrix over the ring
-- of imgs, the images of the variables u_(i,j), v_(i,j) of rigidRing n (in that order)
pairOfTriplesIdeal = (Ap, N, Q, S, T, imgs, gbStrategy) -> (
    kk := ring first Ap; n := #Ap;
    F := apply(Ap, focalPoint);
    -- world coordinates: the focal points of T, then one of S (or a unit vector)
    N2 := fold((a, b) -> a | b, apply(T, t -> F#t));
    rest := select(S, s -> not member(s, T));
    if #rest > 0 then N2 = N2 | F#(first rest) else (
        k := 0;
        while rank N2 < 4 do (e := (id_(kk^4))_{k}; if rank(N2 | e) > rank N2 then N2 = N2 | e; k = k + 1));
    B := new HashTable from apply(unique(S | T), i -> i => Ap#i * N2);
    y := local y; uu := local uu; vv := local vv;
    us := flatten apply(S, s -> apply(3, j -> uu_(s, j)));
    vs := flatten apply(T, t -> apply(3, j -> vv_(t, j)));
    (S1, K1) := stageOne(apply(S, s -> B#s), N * N2, Q, us, gbStrategy);
    S2 := kk(monoid[y_0 .. y_2, us, vs, MonomialOrder => Eliminate 3]);
    V := transpose matrix pack(3, drop(gens S2, 3 + 3 * #S));
    E := stageTwo(S2, K1, take(drop(gens S2, 3), 3 * #S), apply(T, t -> B#t), V, gbStrategy);
    R := ring first imgs;
    (map(R, S2, toList(3 : 0_R) | flatten apply(S, s -> apply(3, j -> imgs#(3 * s + j)))
            | flatten apply(T, t -> apply(3, j -> imgs#(3 * n + 3 * t + j))))) E)

-- the ring of the certificate's bases: the variables of R with v_(1,2) last, grevlex, in the
-- standard grading (see rigidCertificate); (S, the map R -> S)
certificateRing = memoize (R -> (
    n := numgens R // 6;
    x1 := R_(3 * n + 2);
    ord := delete(x1, gens R) | {x1};
    S := (coefficientRing R)(monoid[ord]);
    (S, map(S, R, apply(gens R, w -> S_(position(ord, z -> z == w)))))))

-- the certificate above for a candidate Jc (a matrix over R or over certificateRing R,
-- normal-form coordinates, contained in J_A): (true or false, minimal generators of Jc over R
-- (null when false), a list of (check, outcome), codim Jc from the leading terms of its basis)
rigidCertificate = (A, N, Ap, Q, Jc, R, say) -> (
    kk := ring first A; n := #A;
    v := (i, j) -> R_(3 * n + 3 * (i - 1) + j);
    if Ap#0 != map(kk^3, kk^4, {{0,1,0,0},{0,0,1,0},{0,0,0,1}}) or Ap#1 != map(kk^3, kk^4, {{1,0,0,0},{0,0,1,0},{0,0,0,1}}) then
        error "rigidMultiviewIdeal: internal error: the normal form's first two cameras are not coordinate projections";
    -- stage 1 of "TwoStage": K1 in k[y, u]
    (S1, K1) := stageOne(Ap, N, Q, take(gens R, 3 * n), null);
    V := last pointMatrices R;
    -- J'': K1 homogenized in Y and evaluated at Y~(v), and the minors at Y~(v)
    Yt := {v(2,0) * v(1,2), v(1,0) * v(2,2), v(1,1) * v(2,2), v(1,2) * v(2,2)};
    y := local y;
    T := kk(monoid[y_0 .. y_3, take(gens R, 3 * n)]);
    toT := map(T, S1, {0_T, 0_T, 0_T, T_0, T_1, T_2} | drop(gens T, 4));
    ev := map(R, T, Yt | take(gens R, 3 * n));
    Jpp := select(apply(flatten entries K1, g -> ev homogenize(toT g, T_3, {1,1,1,1} | toList(3 * n : 0)))
        | flatten apply(n, i -> flatten entries gens minors(2, sub(Ap#i, R) * transpose matrix{Yt} | V_{i})), g -> g != 0);
    -- l: one linear form of v_1 through the images A'_1 f_j of the focal points in the chart
    -- (they include A'_1 f_4 = (0,0,1), so the lines through it and each other image)
    Ninv := inverse N;
    imgs := for a in A list (fp := Ninv * focalPoint a; if fp_(3, 0) == 0 then continue; Ap#0 * fp);
    ls := unique for e in imgs list (
        if e_(0, 0) == 0 and e_(1, 0) == 0 then continue;
        c := if e_(1, 0) != 0 then e_(1, 0) else e_(0, 0);   -- normalized up to scalar
        (e_(1, 0) / c) * v(1,0) - (e_(0, 0) / c) * v(1,1));
    if #ls == 0 and #imgs > 0 then ls = {v(1,0)};
    checks := {};
    -- a basis of Jc for grevlex with v_12 last, in the standard grading: Jc is multihomogeneous,
    -- so its basis and minimal generators are too (reduction by multihomogeneous elements keeps
    -- multidegrees), and the Hilbert series is in one variable (much cheaper than in Z^(2n)); the
    -- nonzerodivisor criterion below holds for any grading in which z has positive degree
    (S, toS) := certificateRing R;
    I := ideal(if ring Jc === S then Jc else toS Jc);
    G := certificateBasis(I, null);
    say("certificate: basis of the candidate with v_(1,2) last, " | toString numcols G | " elements");
    cd := codim monomialIdeal leadTerm G;
    ok := not any(flatten entries leadTerm G, m -> (first exponents m)#(numgens S - 1) > 0);
    checks = append(checks, ("v_(1,2) a nonzerodivisor (Bayer)", ok));
    G0 := forceGB G;
    inJ := all(Jpp, g -> (toS g) % G0 == 0);
    checks = append(checks, ("J'' contained in the candidate", inJ));
    ok = ok and inJ;
    say("certificate: " | toString(#Jpp) | " polynomials of J'' reduced");
    p := poincare monomialIdeal leadTerm G;
    if ok then (
        -- v_(2,2) and the forms l are nonzerodivisors iff their product z is: one basis of J' + z
        -- from the basis G instead of one per factor
        z := product({v(2,2)} | ls);
        e := p * (1 - (degreesRing S)_0^(first degree toS z));
        nzd := poincare monomialIdeal leadTerm certificateBasis(ideal G + ideal toS z, e) == e;
        checks = append(checks, (toString z | " a nonzerodivisor (Hilbert series)", nzd));
        say("certificate: " | toString z | " a nonzerodivisor: " | toString nzd);
        ok = nzd);
    -- minimal generators of Jc (only when certified; for n = 5 the longest step) from a basis
    -- computed Hilbert-driven with the series of G, the true one
    if not ok then return (ok, null, checks, cd);
    poincare I = p;
    (ok, sub(mingens I, R), checks, cd))

-- a Groebner basis (a matrix) of a homogeneous ideal I over S: by MathicGB (groebnerBasis,
-- Strategy => "MGB") over ZZ/p, p < 2^16 (for larger p groebnerBasis itself uses gb; for these
-- grevlex bases MathicGB is several times faster than gb and than F4), over QQ (which MGB does not
-- take) by gb, Hilbert-driven when a series numerator is given: a driven basis expects at least
-- as many leading terms in each degree as there are (the true series of each check is
-- coefficientwise at least the expected one, see above), so it is never cut short
certificateBasis = (I, hs) -> (
    if char ring I > 0 then groebnerBasis(I, Strategy => "MGB") else (
        if hs =!= null then poincare I = hs;
        gens gb I))

-- what the certificate of "Triples" checked: {(check, outcome)} and the codimension
RigidCertificate = new Type of HashTable
RigidCertificate.synonym = "rigid multiview certificate"
net RigidCertificate := c -> stack({net("RigidCertificate: J' = J_A, codim " | toString c#"codim")}
    | apply(c#"checks", ch -> net("  " | ch#0 | ": " | (if ch#1 then "yes" else "NO"))))

-- Strategy "Triples"
triplesRigidIdeal = (A, Q, strategy, gbStrategy, say) -> (
    kk := ring first A; n := #A;
    if n < 3 then return twoStageRigidIdeal(A, Q, strategy, gbStrategy, say);
    (N, M, Ap) := sparseNormalForm A;
    R := rigidRing(n, CoefficientRing => kk);
    QR := ring Q;
    symmetric := Q == (map(QR, QR, drop(gens QR, 4) | take(gens QR, 4))) Q;
    -- the pairs straight into the certificate's ring (saves a ring map of their union)
    (CS, toCS) := certificateRing R;
    imgs := apply(gens R, w -> toCS w);
    back := map(R, CS, apply(gens CS, q -> R_(position(imgs, r -> r == q))));
    swapR := drop(gens R, 3 * n) | take(gens R, 3 * n);
    swapUV := map(CS, CS, apply(gens CS, q -> toCS swapR#(index back q)));
    trip := subsets(n, 3);
    pieces := flatten for S in trip list for T in trip list (
        if symmetric and S > T then continue;
        E := pairOfTriplesIdeal(Ap, N, Q, S, T, imgs, gbStrategy);
        if symmetric and S != T then {E, swapUV E} else {E});
    -- overlapping pairs give the same reduced basis elements (for n = 4 half of them): kept once
    Jc := matrix{unique flatten apply(flatten pieces, E -> flatten entries E)};
    say("pairs of triples: " | toString numcols Jc | " polynomials");
    (ok, mg, checks, cd) := rigidCertificate(A, N, Ap, Q, Jc, R, say);
    if not ok then (
        say("the certificate failed (" | toString select(checks, c -> not c#1) | "): falling back to TwoStage");
        return twoStageRigidIdeal(A, Q, strategy, gbStrategy, say));
    J := ideal mg;
    -- kept with the ideal (and its image in the original coordinates): what was checked, and
    -- the codimension read off the certificate's basis
    J.cache#"rigidCertificate" = new RigidCertificate from {"checks" => checks, "codim" => cd};
    say("certified: " | toString numgens J | " minimal generators");
    (J, M))
