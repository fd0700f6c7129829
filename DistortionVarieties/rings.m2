-- rings.m2: the ambient P^N of a distortion, the rational normal scroll S_u (Section 2.2)
-- and the Cayley variety C_u (Section 4, parametrization (20)).
--
-- Coordinates of P^N are named after the coordinates of P^n: the copy of x_i that is
-- multiplied by lambda^e is x_i_e (one parameter) or x_i_(e_1,..,e_r) (r parameters).
-- E.g. QQ[a,b,c] with u = (1,2,3) gives a_0,a_1,b_0,b_1,b_2,c_0,...,c_3 as in (11).

ringData = new MutableHashTable   -- distortion ring S => its description
ringCache = new MutableHashTable  -- (R, configuration, Variable, coefficient ring) => S

exponentIndex = (e, r) -> if r == 1 then e#0 else toSequence e

indexedName = (b, idx) -> (
    idxs := toList sequence idx;
    if instance(b, Symbol) then (
        if #idxs == 1 then b_(idxs#0) else b_(toSequence idxs))
    else if instance(b, IndexedVariable) then (
        b#0_(toSequence(toList sequence(b#1) | idxs)))
    else null)

letterSymbols = m -> (
    if m <= 26 then apply(m, i -> getSymbol ascii(97 + i)) else null)

-- the variable names of P^N, given one base name per coordinate of P^n
distortionNames = (bases, sys, var) -> (
    U := sys#"config"; r := sys#"r";
    flatten for i to #U - 1 list for e in U#i list (
        idx := exponentIndex(e, r);
        if var =!= null then indexedName(var, toSequence({i} | toList sequence idx))
        else (
            nm := indexedName(bases#i, idx);
            if nm === null then error "distortionRing: cannot derive variable names; use the option Variable => symbol y";
            nm)))

toVariableSymbol = (fn, v) -> (
    if v === null then null
    else if instance(v, Symbol) then v
    else if instance(v, String) then getSymbol v
    else error(fn | ": expected the option Variable to be a Symbol or a String, got " | toString v))

makeDistortionRing = (fn, R, bases, kk, sys, var) -> (
    key := (R, sys#"config", var, kk);
    if ringCache#?key then return ringCache#key;
    names := distortionNames(bases, sys, var);
    if #unique names != #names then
        error(fn | ": the derived variable names are not distinct; use the option Variable => symbol y");
    S := kk(monoid[names]);
    U := sys#"config";
    offsets := prepend(0, accumulate(plus, 0, apply(U, ui -> #ui)));
    blocks := apply(#U, i -> toList(offsets#i .. offsets#i + #(U#i) - 1));
    ringData#S = new HashTable from {
        "source" => R, "system" => sys, "blocks" => blocks,
        "parametrization" => flatten apply(#U, i -> apply(U#i, e -> (i, e)))};
    ringCache#key = S;
    S)

distortionRing = method(Options => {Variable => null, CoefficientRing => QQ})
distortionRing(Ring, List) := PolynomialRing => o -> (R, u) -> (
    sys := toSystem("distortionRing", u);
    checkRing("distortionRing", R, sys);
    makeDistortionRing("distortionRing", R, apply(gens R, baseName), coefficientRing R, sys,
        toVariableSymbol("distortionRing", o.Variable)))
distortionRing List := PolynomialRing => o -> u -> (
    sys := toSystem("distortionRing", u);
    n1 := #(sys#"config");
    var := toVariableSymbol("distortionRing", o.Variable);
    letters := letterSymbols n1;
    if var === null and letters === null then var = getSymbol "x";
    if not isField o.CoefficientRing then
        error("distortionRing: expected CoefficientRing to be a field, got " | toString o.CoefficientRing);
    makeDistortionRing("distortionRing", null, letters, o.CoefficientRing, sys, var))

distortionRingData = S -> (
    if not ringData#?S then error("expected a ring made by distortionRing, got " | toString S);
    ringData#S)

-- the concatenated Hankel matrix of Example 2.1, (11): one 2 x u_i block per coordinate
hankelMatrix = S -> (
    D := distortionRingData S;
    blocks := select(D#"blocks", b -> #b >= 2);
    if #blocks == 0 then return map(S^2, S^0, 0);
    fold((A, B) -> A | B, apply(blocks, b -> matrix{apply(drop(b, -1), j -> S_j), apply(drop(b, 1), j -> S_j)})))

scrollIdeal = method(Options => {Variable => null, CoefficientRing => QQ})
scrollIdeal(Ring, List) := Ideal => o -> (R, u) -> (
    scrollFromRing("scrollIdeal", distortionRing(R, u, Variable => o.Variable), u))
scrollIdeal List := Ideal => o -> u -> (
    scrollFromRing("scrollIdeal", distortionRing(u, Variable => o.Variable, CoefficientRing => o.CoefficientRing), u))
scrollFromRing = (fn, S, u) -> (
    sys := (distortionRingData S)#"system";
    if sys#"vector" === null then
        error(fn | ": expected a one-parameter distortion vector u in N^(n+1); for the configuration " | toString u
            | " use cayleyIdeal");
    minors(2, hankelMatrix S))

-- The Cayley configuration of (20): the column of the coordinate x_i lambda^e is (e_i, e)
-- in Z^(n+1) x Z^r.  Its toric ideal is the ideal of C_u.
cayleyMatrix = method()
cayleyMatrix List := Matrix => U -> (
    sys := toSystem("cayleyMatrix", U);
    cayleyMatrixOf sys)
cayleyMatrixOf = sys -> (
    C := sys#"config"; n1 := #C; r := sys#"r";
    transpose matrix flatten apply(n1, i -> apply(C#i, e -> apply(n1, k -> if k == i then 1 else 0) | e)))

cayleyIdeal = method(Options => {Variable => null, CoefficientRing => QQ})
cayleyIdeal(Ring, List) := Ideal => o -> (R, U) -> (
    cayleyFromRing distortionRing(R, U, Variable => o.Variable))
cayleyIdeal List := Ideal => o -> U -> (
    cayleyFromRing distortionRing(U, Variable => o.Variable, CoefficientRing => o.CoefficientRing))
cayleyFromRing = S -> (
    A := cayleyMatrixOf (distortionRingData S)#"system";
    -- a toric ideal with a trivial lattice (A injective) is zero; 4ti2 wants a nonzero kernel
    if rank A == numcols A then return ideal(0_S);
    -- 4ti2's Markov basis (FourTiTwo) is a minimal generating set of the toric ideal; it is far
    -- faster than eliminating the parametrization (20).
    trim toricMarkov(A, S))
