-- degrees.m2: Proposition 3.1, Theorem 3.2 (formula (17)), Corollary 3.3, Example 3.4 (18)
-- and their iterated versions for configurations that satisfy Proposition 4.2.

-- the Chow point of a monomial ideal M (proof of Theorem 3.2): its j-th coordinate is the
-- degree of the saturation M : <x_j>^infinity (0 when the saturation is the unit ideal)
chowPoint = method()
chowPoint MonomialIdeal := List => M -> (
    R := ring M;
    apply(numgens R, j -> (
        Mj := saturate(M, R_j);
        if Mj == 1 then 0 else degree Mj)))
chowPoint Ideal := List => M -> (
    if not all(flatten entries gens M, g -> g == 0 or #terms g == 1) then
        error("chowPoint: expected a monomial ideal, but " | toString M | " has a generator that is not a monomial");
    chowPoint monomialIdeal M)

-- formula (17) for a one-parameter vector u
saturationDegree = (I, u) -> (
    c := chowPoint weightedInitialIdeal(I, u);
    sum(#u, j -> u#j * c#j))

projectiveDimension = I -> dim I - 1

distortionDegree = method()
distortionDegree(Ideal, List) := ZZ => (I, u) -> (
    fn := "distortionDegree";
    sys := toSystem(fn, u);
    checkRing(fn, ring I, sys);
    checkHomogeneous(fn, I);
    key := (symbol distortionDegree, sys#"config");
    if I.cache#?key then return I.cache#key;
    I.cache#key = (
        if sys#"vector" =!= null then saturationDegree(I, sys#"vector")
        else (
            -- Proposition 4.2: X_[u] = (X_[w_1 .. w_(r-1)])_[w_r]; the intermediate ideals come
            -- from Theorem 3.10 (no elimination), the last step from formula (17)
            data := checkIterated(fn, sys);
            steps := data#"steps";
            k := #steps - 1;
            while k >= 0 and all(steps#k, x -> x == 0) do k = k - 1;
            if k < 0 then degree I
            else saturationDegree(iterateSteps(fn, I, take(steps, k), "Diagonal"), steps#k))))

-- Example 3.4, formula (18): the hypersurface V(psi), deg = d |u| - Psi(u) with Psi the
-- min-plus tropicalization of psi (the support function of its Newton polytope)
distortionDegree(RingElement, List) := ZZ => (psi, u) -> (
    fn := "distortionDegree";
    sys := toSystem(fn, u);
    if sys#"vector" === null then
        error(fn | ": formula (18) needs a one-parameter vector u in N^(n+1), got " | toString u);
    checkRing(fn, ring psi, sys);
    if psi == 0 or not isHomogeneous psi or first degree psi < 1 then
        error(fn | ": expected a nonconstant homogeneous polynomial psi, got " | toString psi);
    v := sys#"vector";
    d := first degree psi;
    d * sum v - min apply(exponents psi, nu -> sum(#v, k -> nu#k * v#k)))

-- Proposition 3.1: deg X * (sum of the dim(X)+1 largest entries of u)
propositionBound = (degX, dimX, u) -> degX * sum take(rsort u, dimX + 1)

degreeBound = method()
degreeBound(Ideal, List) := ZZ => (I, u) -> (
    fn := "degreeBound";
    sys := toSystem(fn, u);
    checkRing(fn, ring I, sys);
    checkHomogeneous(fn, I);
    if sys#"vector" =!= null then propositionBound(degree I, projectiveDimension I, sys#"vector")
    else (
        -- Prop 3.1 applied once per step of the decomposition of Prop 4.2 (Table 2,
        -- penultimate column; Example 4.3): each step raises the dimension by one
        data := checkIterated(fn, sys);
        b := degree I; d := projectiveDimension I;
        for w in data#"steps" do if any(w, x -> x > 0) then (b = propositionBound(b, d, w); d = d + 1);
        b))

-- Corollary 3.3: deg X_[u] equals the bound (14) iff V(L_u) meets X nowhere.  L_u consists
-- of the coordinates after position c_+ (u sorted increasingly) and c_+ - c + 1 generic
-- linear forms in the coordinates of positions c_-..c_+; "generic" means random
-- coefficients from the coefficient field, so the answer is correct with high probability.
attainsDegreeBound = method()
attainsDegreeBound(Ideal, List) := Boolean => (I, u) -> (
    fn := "attainsDegreeBound";
    sys := toSystem(fn, u);
    if sys#"vector" === null then
        error(fn | ": Corollary 3.3 needs a one-parameter vector u in N^(n+1), got " | toString u);
    R := ring I;
    checkRing(fn, R, sys);
    checkHomogeneous(fn, I);
    v := sys#"vector";
    perm := sortPermutation v;           -- v_perm is increasing
    w := v_perm;
    c := codim I;
    n := #v - 1;
    cm := min select(toList(0 .. n), k -> w#k == w#c);
    cp := max select(toList(0 .. n), k -> w#k == w#c);
    kk := coefficientRing R;
    L := apply(toList(cp + 1 .. n), k -> R_(perm#k))
        | apply(cp - c + 1, t -> sum(toList(cm .. cp), k -> random(kk) * R_(perm#k)));
    dim(I + ideal(L | {0_R})) == 0)

sortPermutation = v -> apply(sort apply(#v, k -> (v#k, k)), p -> p#1)

-- The degree once more, as a count of points: V(I) meets a random linear space of complementary
-- dimension in deg V(I) points (with multiplicity) when the space is generic.  Computed in the
-- space itself (I pulled back along a random linear embedding P^(N-D) -> P^N), over a prime
-- field, so that it is independent of the Hilbert-series degree of I.  Why by hand: M2's
-- degree of a linear section needs the section first, and the pullback is two lines.
sectionDegree = method(Options => {RandomSeed => null, CoefficientRing => null})
sectionDegree Ideal := ZZ => o -> I -> (
    fn := "sectionDegree";
    R := ring I;
    if not isHomogeneous I then error(fn | ": expected a homogeneous ideal; the generator "
        | toString first select(flatten entries gens I, g -> not isHomogeneous g) | " is not homogeneous");
    if any(degrees R, d -> d != {1}) then
        error(fn | ": expected a standard graded ring (every variable of degree {1}), got degrees "
            | toString unique degrees R);
    kk := if o.CoefficientRing =!= null then o.CoefficientRing
        else if char R > 0 then coefficientRing R else ZZ/32003;
    if not (instance(kk, Ring) and char kk > 0 and isField kk) then
        error(fn | ": expected a prime field ZZ/p as CoefficientRing, got " | toString kk);
    if o.RandomSeed =!= null then (
        if not instance(o.RandomSeed, ZZ) then error(fn | ": RandomSeed must be an integer, got " | toString o.RandomSeed);
        setRandomSeed o.RandomSeed);
    S := kk(monoid R);
    Ip := sub(I, S);
    D := dim Ip - 1;
    if D < 0 then return 0;
    T := kk(monoid[Variables => numgens R - D]);
    K := (map(T, S, random(T^1, T^{numgens R : -1}))) Ip;
    if dim K != 1 then
        error(fn | ": the random linear space meets V(I) in dimension " | toString(dim K - 1)
            | ", not in finitely many points; try another RandomSeed");
    degree K)
