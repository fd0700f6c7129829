-- ideals.m2: the prime ideal of X_[u] three ways.
--   "Groebner"  Theorem 3.10: scroll quadrics + distortions of a Groebner basis for -u
--   "Eliminate" the graph of the parametrization (10)/(20), then elimination
--   "Iterated"  Proposition 4.2: a succession of one-parameter distortions (Theorem 3.10 each)

distortionStrategies = {"Groebner", "Eliminate", "Iterated"}

-- A Groebner basis of I for a term order refining the weights -u: for homogeneous I the
-- weights (m - u_i), m = max(u) + 1, select the same initial forms as -u (they differ by
-- m times the degree), ties broken by GRevLex.  This is the ring of the paper's Example 3.5.
weightedRing = (R, u) -> (
    m := max u + 1;
    newRing(R, MonomialOrder => {Weights => apply(u, x -> m - x)}))

weightedGroebnerBasis = (I, u) -> (
    R := ring I;
    Rw := weightedRing(R, u);
    back := map(R, Rw, gens R);
    apply(flatten entries gens gb (map(Rw, R, gens Rw)) I, g -> back g))

-- in_{-u}(I), as a monomial ideal of R
weightedInitialIdeal = method()
weightedInitialIdeal(Ideal, List) := MonomialIdeal => (I, u) -> (
    if not (#u == numgens ring I and all(u, e -> instance(e, ZZ) and e >= 0)) then
        error("weightedInitialIdeal: expected u a list of " | toString numgens ring I | " nonnegative integers, got " | toString u);
    R := ring I;
    Rw := weightedRing(R, u);
    back := map(R, Rw, gens R);
    monomialIdeal back leadTerm gens gb (map(Rw, R, gens Rw)) I)

groebnerDistortion = (fn, I, S, ord) -> (
    u := (distortionRingData S)#"system"#"vector";
    G := weightedGroebnerBasis(I, u);
    minors(2, hankelMatrix S) + ideal flatten apply(G, g ->
        apply(maxDistortion(g, u) + 1, i -> distortInto(fn, g, i, S, ord))))

-- the graph of (20): y_(i,e) = x_i lambda^e, made Z^(1+r)-homogeneous by
-- deg x_i = (1,0), deg lambda_k = (0,e_k), deg y_(i,e) = (1,e), then eliminate x and lambda.
eliminateDistortion = (I, S) -> (
    D := distortionRingData S;
    sys := D#"system"; r := sys#"r"; R := ring I;
    n1 := numgens R; kk := coefficientRing R;
    xs := apply(n1, i -> (local dvX)_i);
    ts := apply(r, k -> (local dvL)_k);
    ys := apply(gens S, baseName);
    zero := toList(r : 0);
    degs := apply(n1, i -> {1} | zero) | apply(r, k -> {0} | apply(r, l -> if l == k then 1 else 0))
        | apply(D#"parametrization", ie -> {1} | ie#1);
    T := kk(monoid[xs | ts | ys, Degrees => degs, Heft => toList(r + 1 : 1)]);
    xT := take(gens T, n1); tT := take(gens T, {n1, n1 + r - 1}); yT := drop(gens T, n1 + r);
    param := apply(#yT, j -> (
        (i, e) := toSequence (D#"parametrization")#j;
        yT#j - xT#i * product(r, k -> (tT#k)^(e#k))));
    J := (map(T, R, xT)) I + ideal param;
    E := eliminate(xT | tT, J);
    toS := map(S, T, toList(n1 + r : 0_S) | gens S);
    ideal toS gens E)

-- Proposition 4.2.  Returns (true, steps) or (false, reason).  steps is a list of the
-- one-parameter vectors w_1..w_r (w_k has one entry per coordinate after k-1 steps), with
-- "items": the final list of pairs (i, exponent vector) in the order of the last ring.
iteratedDecomposition = sys -> (
    U := sys#"config"; r := sys#"r";
    items := apply(#U, i -> (i, {}));
    steps := {};
    for k from 0 to r - 1 do (
        w := {};
        newItems := {};
        for it in items do (
            (i, prefix) := it;
            fiber := select(U#i, e -> take(e, k) == prefix);
            vals := sort unique apply(fiber, e -> e#k);
            if vals != toList(0 .. #vals - 1) then
                return (false, "the fiber of u_" | toString i | " over " | toString prefix | " has "
                    | toString(k + 1) | "-th coordinates " | toString vals | ", not an initial segment {0,...,m} of N");
            w = append(w, #vals - 1);
            newItems = newItems | apply(vals, a -> (i, append(prefix, a))));
        steps = append(steps, w);
        items = newItems);
    (true, new HashTable from {"steps" => steps, "items" => items}))

isIteratedSystem = sys -> first iteratedDecomposition sys

checkIterated = (fn, sys) -> (
    (ok, data) := iteratedDecomposition sys;
    if not ok then
        error(fn | ": the configuration is not a succession of one-parameter distortions by initial segments (Prop 4.2): "
            | data);
    data)

-- X_[u] = (...((X_[w_1])_[w_2])...)_[w_r], each step by Theorem 3.10 ("Groebner").  Steps
-- with w_k = 0 (a parameter that occurs nowhere) only rename the coordinates.
iterSymbol = local dvIter  -- base name of the coordinates of the intermediate rings
distortionStep = (fn, J, w, ord) -> (
    if any(w, x -> x > 0) then
        groebnerDistortion(fn, J, distortionRing(ring J, w, Variable => iterSymbol), ord)
    else (
        Sk := distortionRing(ring J, apply(w, x -> {{0}}), Variable => iterSymbol);
        (map(Sk, ring J, gens Sk)) J))

iterateSteps = (fn, I, steps, ord) -> fold((J, w) -> distortionStep(fn, J, w, ord), I, steps)

iteratedDistortion = (fn, I, S, ord) -> (
    D := distortionRingData S;
    data := checkIterated(fn, D#"system");
    J := iterateSteps(fn, I, data#"steps", ord);
    -- the last ring's variables are the pairs (i, e) in the order data#"items"; send each
    -- to the coordinate x_i lambda^e of S
    position := new HashTable from apply(#(D#"parametrization"), j -> (D#"parametrization")#j => j);
    toS := map(S, ring J, apply(data#"items", ie -> S_(position#ie)));
    toS J)

distortionIdeal = method(Options => {
        Strategy => null, Variable => null, ScrollOrder => "Diagonal", MinimalGenerators => true})
distortionIdeal(Ideal, List) := Ideal => o -> (I, u) -> (
    fn := "distortionIdeal";
    R := ring I;
    sys := toSystem(fn, u);
    checkRing(fn, R, sys);
    checkHomogeneous(fn, I);
    if not member(o.ScrollOrder, scrollOrders) then
        error(fn | ": unknown ScrollOrder " | toString o.ScrollOrder | "; expected \"Diagonal\" or \"AntiDiagonal\"");
    s := o.Strategy;
    if s === null then s = (
        if sys#"vector" =!= null then "Groebner"
        else if isIteratedSystem sys then "Iterated"
        else "Eliminate");
    checkStrategy(fn, s, distortionStrategies);
    if s == "Groebner" and sys#"vector" === null then
        error(fn | ": Strategy => \"Groebner\" (Theorem 3.10) needs a one-parameter vector u in N^(n+1); for the configuration "
            | toString u | " use Strategy => \"Iterated\" (Prop 4.2) or \"Eliminate\"");
    if s == "Iterated" then checkIterated(fn, sys);
    key := (symbol distortionIdeal, sys#"config", s, o.Variable, o.ScrollOrder, o.MinimalGenerators);
    if I.cache#?key then return I.cache#key;
    S := distortionRing(R, u, Variable => o.Variable);
    J := (
        if s == "Groebner" then groebnerDistortion(fn, I, S, o.ScrollOrder)
        else if s == "Eliminate" then eliminateDistortion(I, S)
        else iteratedDistortion(fn, I, S, o.ScrollOrder));
    if o.MinimalGenerators then J = trim J;
    I.cache#key = J)

isIteratedConfiguration = method()
isIteratedConfiguration List := Boolean => U -> isIteratedSystem toSystem("isIteratedConfiguration", U)

iteratedSteps = method()
iteratedSteps List := List => U -> (
    (checkIterated("iteratedSteps", toSystem("iteratedSteps", U)))#"steps")
