-- interpolation.m2: the graded pieces of J_A from sampled points, one multidegree at a time
-- (no elimination).  For a multidegree d in N^(2n):
--   dim (J_A)_d = #monomials of degree d - rank of their values at sampled points of V(J_A),
-- with #monomials + Margin points; the points come from random X and Y = X + w with w on the
-- unit sphere through its rational parametrization w = (2s, 2t, s^2 + t^2 - 1)/(s^2 + t^2 + 1)
-- (Y scaled by s^2 + t^2 + 1, so no division and no square roots), u_i = A_i X, v_i = A_i Y.
-- The points are Zariski dense in V(J_A), so the rank is the true one unless every maximal
-- minor vanishes at them: a probabilistic statement over ZZ/p.  The minimal generators in
-- degree d are dim (J_A)_d - dim (R_1 J_A)_d, where (R_1 J_A)_d is spanned by the variables of
-- block b times a basis of (J_A)_(d - e_b).
--
-- This is the session version: the values are computed with ring maps, about 20 ms per point for
-- 6561 monomials, so it suits multidegrees up to a few hundred monomials.  The driver's numpy
-- version (driver/interp.py) does the large pieces and the sweeps; the tests compare the two.

-- the random points: one list of 2n column vectors per point
rigidSample = (A, count) -> (
    kk := ring first A;
    apply(count, k -> (
        q := 0_kk; s := 0_kk; t := 0_kk;
        while q == 0 do (s = random kk; t = random kk; q = s^2 + t^2 + 1);
        x := apply(3, i -> random kk);
        X := transpose matrix{append(x, 1_kk)};
        Y := transpose matrix{{q * x#0 + 2 * s, q * x#1 + 2 * t, q * x#2 + s^2 + t^2 - 1, q}};
        apply(A, a -> a * X) | apply(A, a -> a * Y))))

-- a basis of (J_A)_d, as a 1 x dim matrix of polynomials, kept for the last 64 (A, d)
interpolationCache = boundedCache 64
rigidPiece = (A, d, margin) -> cacheLookup(interpolationCache, (A, d, margin), () -> (
        kk := ring first A;
        R := rigidRing(#A, CoefficientRing => kk);
        B := basis(d, R);
        if numcols B == 0 then return map(R^1, R^0, 0);
        pts := rigidSample(A, numcols B + margin);
        E := matrix apply(pts, pt -> {sub(B, matrix{flatten apply(pt, c -> flatten entries c)})});
        -- nullSpace of a mutable matrix (FFPACK, dense): much faster than ker here
        B * sub(matrix nullSpace mutableMatrix sub(E, kk), R)))

rigidGeneratorCount = method(Options => {Margin => 20, RandomSeed => null})
rigidGeneratorCount(List, List) := HashTable => o -> (A, d) -> (
    fn := "rigidGeneratorCount";
    A = checkGeneralPosition(fn, A);
    kk := ring first A;
    if not isFinitePrimeField kk then error(fn | ": expected cameras over a finite field ZZ/p, got " | toString kk);
    if char kk < 1009 then
        error(fn | ": the prime " | toString char kk | " is too small for the sampling; expected p >= 1009");
    if #d != 2 * #A or any(d, x -> not instance(x, ZZ)) then
        error(fn | ": expected a multidegree of " | toString(2 * #A) | " integers (u_1..u_n, v_1..v_n), got " | toString d);
    if any(d, x -> x < 0) then error(fn | ": the multidegree " | toString d | " has negative entries");
    if not (instance(o.Margin, ZZ) and o.Margin >= 1) then
        error(fn | ": expected Margin a positive integer, got " | toString o.Margin);
    if o.RandomSeed =!= null then setRandomSeed o.RandomSeed;
    R := rigidRing(#A, CoefficientRing => kk);
    F := rigidPiece(A, d, o.Margin);
    below := flatten for b to #d - 1 list (
        if d#b == 0 then continue;
        G := rigidPiece(A, apply(#d, i -> d#i - (if i == b then 1 else 0)), o.Margin);
        if numcols G == 0 then continue;
        {matrix{apply(3, j -> R_(3 * b + j))} ** G});
    r := if #below == 0 then 0
        else rank mutableMatrix sub(last coefficients(fold((a, c) -> a | c, below), Monomials => basis(d, R)), kk);
    new HashTable from {"dim" => numcols F, "generators" => numcols F - r, "monomials" => numcols basis(d, R)})

-- the multidegrees of total degree t involving every camera, up to relabelling the cameras and
-- swapping u and v: {(representative, orbit size)}, the representative the largest of its orbit
fullSupportOrbits = method()
fullSupportOrbits(ZZ, ZZ) := List => (n, t) -> (
    if n < 1 or t < 0 then error("fullSupportOrbits: expected n >= 1 and t >= 0, got " | toString(n, t));
    degs := select(compositions(2 * n, t), d -> all(n, i -> d#i + d#(n + i) > 0));
    perms := permutations n;
    rep := d -> max flatten apply(perms, s -> (
            a := apply(s, i -> d#i); b := apply(s, i -> d#(n + i));
            {a | b, b | a}));
    T := tally apply(degs, rep);
    apply(rsort keys T, k -> (k, T#k)))
