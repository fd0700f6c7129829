-- tropical.m2: tropical varieties through gfan (Section 4.2: Table 4, Theorem 4.4, degrees).
--
-- The fan is traversed by gfan (_tropicaltraverse, with --symmetry when coordinate symmetries
-- are given) from a starting cone.  gfan's own starting-cone search (_tropicalstartingcone) can
-- be very slow (for E, the slowest part by far), so when a parametrization of X is known the
-- starting cone is built from a point of X over Puiseux series instead: the parameters
-- p_j = c_j t^(w_j) with random integers c_j, w_j give a point whose coordinates have
-- valuations val_k = the lowest exponent of t in phi_k(c t^w).  Then omega = -val (gfan's max
-- convention) lies in trop(X).  omega lies in the relative interior of a maximal cone exactly
-- when the homogeneity space of in_omega(I) (read off the exponent differences within the
-- initial forms of the reduced Groebner basis for the weight order refining omega, a Groebner
-- basis of in_omega(I)) has dimension dim I; otherwise (the point landed in a
-- lower-dimensional cone) new random weights are drawn, up to MaxAttempts times.  The marked pair
-- (in_omega(I), reduced Groebner basis) that the traversal starts from is then made by gfan
-- itself (_initialforms --ideal --pair): a pair built in M2 from the same omega is not always
-- in the form _tropicaltraverse expects.
--
-- Conventions: gfan and the fans returned use the max convention (in_omega takes the terms of
-- largest omega-weight); dimensions and f-vectors in Table 4 are in R^n / R1, so the summary
-- subtracts the all-ones lineality from gfan's numbers.

gfanChecked = new MutableHashTable

-- gfan present and at least 0.6 (as gfanInterface requires); clear errors otherwise
checkGfan = fn -> (
    if gfanChecked#?"ok" then return;
    versionCmd := "gfan _version | head -2 | tail -1 | sed 's/gfan//'";
    if findProgram("gfan", "gfan _version", RaiseError => false) === null then
        error(fn | ": gfan not found on the PATH; install it with `make deps` (Debian: apt-get install gfan), version 0.6 or newer");
    if findProgram("gfan", "gfan _version", RaiseError => false, MinimumVersion => ("0.6", versionCmd)) === null then
        error(fn | ": gfan is too old (" | replace("\n", "", get("!" | versionCmd)) | "); version 0.6 or newer is needed, e.g. Debian's package gfan");
    gfanChecked#"ok" = true)

-- gfan is run directly (findProgram/runProgram) and its fan output is read here, because
-- gfanInterface's parser and the Polyhedra fan it builds cost far more than gfan itself for E's
-- fan.  Only the blocks below are read.
gfanProgram = null
runGfan = (fn, args, inp) -> (
    checkGfan fn;
    if gfanProgram === null then gfanProgram = findProgram("gfan", "gfan _version");
    inFile := temporaryFileName() | ".gfan";
    inFile << inp << close;
    r := runProgram(gfanProgram, args | " < " | inFile, RaiseError => false);
    removeFile inFile;
    if r#"return value" != 0 then
        error(fn | ": gfan " | args | " failed (exit " | toString r#"return value" | "): " | r#"error");
    r#"output")

-- gfan input for an ideal: variables renamed x1, x2, ... with equal-length names
gfanVariableNames = m -> (
    w := #toString m;
    apply(m, i -> "x" | concatenate((w - #toString(i + 1)) : "0") | toString(i + 1)))
gfanIdealString = I -> (
    R := ring I;
    names := gfanVariableNames numgens R;
    S := QQ(monoid[apply(names, getSymbol)]);
    toS := map(S, R, gens S);
    "Q[" | demark(",", names) | "]" | newline
        | "{" | demark(",\n", apply(flatten entries gens I, g -> toString toS g)) | "}" | newline)
gfanVectorString = v -> "(" | demark(",", apply(v, toString)) | ")"

-- the blocks of a gfan polyhedral fan that are wanted: name => list of lines, the comments
-- after # removed.  gfan separates blocks by blank lines; the others (CONES: 40000 lines for E)
-- are skipped without looking at their lines.
gfanBlocks = (out, wanted) -> (
    H := new MutableHashTable;
    for b in separate("\n\n", out) do (
        ls := select(lines b, l -> #l > 0);
        if #ls == 0 then continue;
        name := first ls;
        if member(name, wanted) then H#name = apply(drop(ls, 1), l -> first separate("#", l)));
    H)
-- "{0 1 2}" or "0 -1 2": the integers
gfanIntegers = l -> value("{" | replace("[ \t]+", ",", replace("(^[ \t{]+)|([ \t}]+$)", "", l)) | "}")

TropicalFan = new Type of HashTable
TropicalFan.synonym = "tropical fan computed by gfan"
net TropicalFan := T -> net("TropicalFan of dimension " | toString(T#"dim" - 1) | " in R^" | toString T#"ambientDim" | "/R1, "
    | toString(#T#"maximalCones") | " maximal cones")

parseGfanFan = (fn, out) -> (
    B := gfanBlocks(out, {"AMBIENT_DIM", "DIM", "LINEALITY_DIM", "RAYS", "LINEALITY_SPACE", "MAXIMAL_CONES", "MULTIPLICITIES", "F_VECTOR"});
    for k in {"AMBIENT_DIM", "DIM", "LINEALITY_DIM", "RAYS", "MAXIMAL_CONES", "MULTIPLICITIES", "F_VECTOR"} do
        if not B#?k then error(fn | ": gfan's output has no " | k | " block; gfan said: " | substring(0, 300, out));
    new TropicalFan from {
        "ambientDim" => value first B#"AMBIENT_DIM",
        "dim" => value first B#"DIM",
        "linealityDim" => value first B#"LINEALITY_DIM",
        "rays" => apply(B#"RAYS", gfanIntegers),
        "lineality" => if B#?"LINEALITY_SPACE" then apply(B#"LINEALITY_SPACE", gfanIntegers) else {},
        "maximalCones" => apply(B#"MAXIMAL_CONES", gfanIntegers),
        "multiplicities" => apply(B#"MULTIPLICITIES", l -> first gfanIntegers l),
        "fVector" => gfanIntegers first B#"F_VECTOR"})

-- the row/column permutations (and the transposition when m = n) of an m x n matrix whose
-- entries are the variables in row-major order, as permutations of 0 .. m*n-1
matrixPermutations = (m, n) -> (
    perms := flatten apply(permutations m, r -> apply(permutations n, c ->
        flatten apply(m, i -> apply(n, j -> n * r#i + c#j))));
    if m == n then perms | apply(perms, p -> flatten apply(m, i -> apply(n, j -> p#(n * j + i))))
    else perms)

permutationFixes = (I, p) -> (
    R := ring I;
    (map(R, R, apply(p, i -> R_i))) I == I)

coordinateSymmetries = method(Options => {Candidates => null})
coordinateSymmetries(Ideal) := List => o -> I -> (
    fn := "coordinateSymmetries";
    R := ring I;
    m := numgens R;
    cand := if o.Candidates === null then (
            k := floor sqrt m;
            if k * k != m then error(fn | ": without Candidates the variables must form a square matrix (row-major); got " | toString m | " variables");
            matrixPermutations(k, k))
        else if instance(o.Candidates, Sequence) and #o.Candidates == 2 then (
            (a, b) := o.Candidates;
            if a * b != m then error(fn | ": Candidates => (m, n) needs m*n = " | toString m | ", got " | toString o.Candidates);
            matrixPermutations(a, b))
        else if instance(o.Candidates, List) then o.Candidates
        else error(fn | ": expected Candidates a list of permutations or a matrix shape (m, n), got " | toString o.Candidates);
    for p in cand do checkPermutation(fn, p, m);
    select(cand, p -> permutationFixes(I, p)))

checkPermutation = (fn, p, m) -> (
    if not (instance(p, List) and sort p == toList(0 .. m - 1)) then
        error(fn | ": " | toString p | " is not a permutation of 0.." | toString(m - 1)))

-- valuations of the point phi(c t^w): phi a list of polynomials in a ring P with k variables
puiseuxValuations = (phi, c, w) -> (
    P := ring first phi;
    t := local t;
    T := QQ(monoid[t]);
    sb := map(T, P, apply(numgens P, j -> c#j * T_0^(w#j)));
    apply(phi, f -> (
        g := sb f;
        if g == 0 then null else min apply(exponents g, e -> first e))))

-- the dimension of the homogeneity space of in_omega(I), omega nonnegative integers: from
-- the initial forms of the reduced Groebner basis for the weight order refining omega (they
-- are a Groebner basis of in_omega(I))
homogeneityDimension = (I, omega) -> (
    R := ring I;
    S := newRing(R, MonomialOrder => {Weights => omega, GRevLex => numgens R});
    G := flatten entries gens gb sub(I, S);
    wdeg := f -> max apply(exponents f, e -> sum(e, omega, times));
    inits := apply(G, g -> (d := wdeg g; select(exponents g, e -> sum(e, omega, times) == d)));
    diffs := flatten apply(inits, E -> apply(drop(E, 1), e -> e - first E));
    if #diffs == 0 then numgens R else numgens R - rank matrix diffs)

-- a weight omega in the relative interior of a maximal cone, from the parametrization phi:
-- retries until the point lands in a maximal cone
parametrizedWeight = (fn, I, phi, seed, tries, say) -> (
    d := dim I;
    k := numgens ring first phi;
    for attempt from 1 to tries do (
        setRandomSeed(seed + attempt - 1);
        c := apply(k, j -> 1 + random 1000);
        w := apply(k, j -> random 200);
        val := puiseuxValuations(phi, c, w);
        if any(val, v -> v === null) then
            error(fn | ": the Parametrization has a coordinate that vanishes at a random point; expected a point of the torus");
        vmax := max val;
        omega := apply(val, v -> vmax - v);
        h := homogeneityDimension(I, omega);
        say("starting point " | toString attempt | ": homogeneity space of dimension " | toString h | " (need " | toString d | ")");
        if h == d then return omega);
    error(fn | ": no random point of the Parametrization landed in a maximal cone in " | toString tries
        | " tries; raise MaxAttempts or check that the Parametrization is dominant onto V(I)"))

checkParametrization = (fn, I, phi) -> (
    R := ring I;
    if instance(phi, Matrix) then phi = flatten entries phi;
    if not instance(phi, List) or #phi != numgens R or not all(phi, f -> instance(f, RingElement)) then
        error(fn | ": expected the Parametrization as a list of " | toString numgens R | " polynomials (one per variable of " | toString R | ")");
    P := ring first phi;
    if not all(phi, f -> ring f === P) or not instance(P, PolynomialRing) then
        error(fn | ": the Parametrization's polynomials must lie in one polynomial ring");
    if not (coefficientRing P === QQ or coefficientRing P === ZZ) then
        error(fn | ": the Parametrization must have coefficients in QQ or ZZ, got " | toString coefficientRing P);
    Pq := QQ(monoid P);
    phiQ := apply(phi, f -> sub(f, Pq));
    ev := map(Pq, ring I, phiQ);
    if any(flatten entries gens I, g -> ev g != 0) then
        error(fn | ": the Parametrization does not lie on V(I): some generator of I does not vanish on it");
    phiQ)

tropicalFan = method(Options => {Parametrization => null, Symmetry => {}, RandomSeed => 0, MaxAttempts => 10, Verbose => false})
tropicalFan Ideal := TropicalFan => o -> I -> (
    fn := "tropicalFan";
    R := ring I;
    if not instance(R, PolynomialRing) or not (coefficientRing R === QQ) then
        error(fn | ": expected an ideal in a polynomial ring over QQ, got one in " | toString R);
    if not isHomogeneous I then error(fn | ": expected a homogeneous ideal");
    if I == 0 or I == 1 then error(fn | ": expected a proper nonzero ideal");
    if not (instance(o.MaxAttempts, ZZ) and o.MaxAttempts > 0) then
        error(fn | ": expected MaxAttempts a positive integer, got " | toString o.MaxAttempts);
    syms := o.Symmetry;
    if not instance(syms, List) then error(fn | ": expected Symmetry a list of permutations, got " | toString syms);
    for p in syms do (
        checkPermutation(fn, p, numgens R);
        if not permutationFixes(I, p) then error(fn | ": the permutation " | toString p | " does not fix the ideal"));
    param := if o.Parametrization =!= null then o.Parametrization else if I.cache#?Parametrization then I.cache#Parametrization;
    phi := if param === null then null else checkParametrization(fn, I, param);
    key := (TropicalFan, if phi === null then null else toString phi, syms, o.RandomSeed);
    if I.cache#?key then return I.cache#key;
    if not isPrime I then error(fn | ": expected a prime ideal (the traversal finds one connected fan; use Tropical's tropicalVariety(I, Prime => false) otherwise)");
    checkGfan fn;
    t0 := cpuTime();
    say := msg -> if o.Verbose then stderr << "-- tropicalFan: " << msg << " (" << cpuTime() - t0 << " s)" << endl;
    -- the starting cone: gfan's marked pair (in_omega(I), reduced Groebner basis), from gfan
    -- itself in both cases, so that it is consistent with gfan's term orders
    start := if phi === null then runGfan(fn, "_tropicalstartingcone", gfanIdealString I)
        else (
            omega := parametrizedWeight(fn, I, phi, o.RandomSeed, o.MaxAttempts, say);
            runGfan(fn, "_initialforms --ideal --pair", gfanIdealString I | gfanVectorString omega | newline));
    say "starting cone";
    symText := if #syms == 0 then "" else "{" | demark(",", apply(syms, gfanVectorString)) | "}" | newline;
    out := runGfan(fn, "_tropicaltraverse" | (if #syms > 0 then " --symmetry" else ""), start | symText);
    say "traversed";
    T := parseGfanFan(fn, out);
    say "read gfan's fan";
    I.cache#key = T)

-- dim, lineality, f-vector modulo lineality and multiplicities, in R^n / R1 as in Table 4
tropicalSummary = method(Options => options tropicalFan)
tropicalSummary Ideal := HashTable => o -> I -> tropicalSummary tropicalFan(I, o)
tropicalSummary TropicalFan := HashTable => o -> T -> (
    mult := T#"multiplicities";
    new HashTable from {
        "dim" => T#"dim" - 1,
        "lineality" => T#"linealityDim" - 1,
        "fVector" => drop(T#"fVector", 1),
        "multiplicities" => tally mult,
        "maximalCones" => #mult})

-- Theorem 4.4 ---------------------------------------------------------------------------
-- X in P^n re-embedded into P^N by repeating x_i |u_i| times (in the order of the
-- configuration, which is the order of the variables of distortionIdeal's ring); the rows of
-- u~ (one per parameter, then the all-ones row) span trop(1_[u]).

reembed = (v, sizes) -> flatten apply(#sizes, i -> toList(sizes#i : v#i))

distortionRowspace = sys -> (
    U := sys#"config"; r := sys#"r";
    apply(r, k -> flatten apply(U, ui -> apply(ui, e -> e#k))) | {toList(sum(U, ui -> #ui) : 1)})

-- the maximal cones of trop(X) + rowspace(u~) that have full dimension, as (rays, lineality)
-- pairs in R^(N+1), each with the multiplicity of its cone of trop(X) and its index in T
sumCones = (T, sys) -> (
    sizes := apply(sys#"config", ui -> #ui);
    rs := distortionRowspace sys;
    rays := apply(T#"rays", v -> reembed(v, sizes));
    lin := apply(T#"lineality", v -> reembed(v, sizes)) | rs;
    -- full dimension: each ray of sigma (modulo the lineality of trop(X)) adds one dimension
    -- to the lineality span of the sum (non-simplicial cones have more rays than that)
    target := T#"dim" - T#"linealityDim" + rank matrix lin;
    select(apply(#T#"maximalCones", j -> (
        C := T#"maximalCones"#j;
        (apply(C, i -> rays#i), lin, T#"multiplicities"#j, j))),
        c -> rank matrix(c#0 | c#1) == target))

checkDistortionArguments = (fn, T, u) -> (
    if not instance(T, TropicalFan) then error(fn | ": expected a TropicalFan (from tropicalFan), got " | toString class T);
    sys := toSystem(fn, u);
    if #sys#"config" != T#"ambientDim" then
        error(fn | ": the configuration has " | toString(#sys#"config") | " sets u_i but the fan lives in R^" | toString T#"ambientDim");
    sys)

-- a point in the relative interior of the cone (rays, lineality): the sum of its rays
coneSumPoint = (rays, lin) -> if #rays == 0 then toList(#(first lin) : 0) else sum(rays, r -> r)

-- Polyhedra decides membership in a cone (linear programming)
coneOf = (rays, lin) -> (
    m := #(first(rays | lin));
    toM := L -> if #L == 0 then map(QQ^m, QQ^0, 0) else transpose matrix apply(L, v -> apply(v, x -> x / 1));
    coneFromVData(toM rays, toM lin))

tropicalDistortionCheck = method()
tropicalDistortionCheck(TropicalFan, TropicalFan, List) := HashTable => (T, Tu, u) -> (
    fn := "tropicalDistortionCheck";
    sys := checkDistortionArguments(fn, T, u);
    N1 := sum(sys#"config", ui -> #ui);
    if Tu#"ambientDim" != N1 then
        error(fn | ": the second fan lives in R^" | toString Tu#"ambientDim" | "; trop(X_[u]) lives in R^" | toString N1);
    S := sumCones(T, sys);
    sumC := apply(S, c -> coneOf(c#0, c#1));
    dirC := apply(Tu#"maximalCones", C -> coneOf(apply(C, i -> Tu#"rays"#i), Tu#"lineality"));
    dimSum := if #S == 0 then null else rank matrix((first S)#0 | (first S)#1);
    inSum := all(Tu#"maximalCones", C -> (
        p := transpose matrix{coneSumPoint(apply(C, i -> Tu#"rays"#i), Tu#"lineality") / 1};
        any(sumC, K -> contains(K, p))));
    inDirect := all(S, c -> (
        p := transpose matrix{coneSumPoint(c#0, c#1) / 1};
        any(dirC, K -> contains(K, p))));
    new HashTable from {"dimDirect" => Tu#"dim" - 1, "dimSum" => if dimSum === null then null else dimSum - 1,
        "directInSum" => inSum, "sumInDirect" => inDirect,
        "agree" => inSum and inDirect and dimSum =!= null and dimSum == Tu#"dim"})

-- degrees (the method after Theorem 4.4) ----------------------------------------------------
-- deg X_[u] = the number of points, with multiplicity, of (trop(X) + rowspace(u~)) and xi + L,
-- L the standard tropical linear space of codimension c = dim X_[u] (projective) and xi
-- generic.  In the min convention L = {w : min(w) is attained at least c + 1 times}; gfan's
-- fans are in the max convention, so the cones are negated.  For each full-dimensional cone
-- K = sigma + rowspace, the points s of span K with s - xi in L are the vertices of a
-- polyhedron (below, Polyhedra); such a point with tie set rho counts when s lies in K, with
-- multiplicity m_sigma [Z^(N+1) : L_sigma + L_u + Z e_j (j not in rho) + Z 1], L_sigma the
-- (re-embedded) lattice of span sigma and L_u that of the row space.  This index is the
-- product of the multiplicity of K in trop(X_[u]) and of the intersection multiplicity when the
-- multiplication map X x 1_[u] -> X_[u] is birational, which holds for the configurations of
-- the paper (each parameter has an exponent difference 1 in some u_i).
-- Written here because no M2 package intersects tropical cycles with a translated linear space.

saturatedBasis = V -> (
    -- a basis of (span of the columns of V) cap Z^m
    K := gens ker transpose V;
    gens ker transpose K)

latticeIndex = M -> (
    (D, P, Q) := smithNormalForm M;
    product apply(min(numrows D, numcols D), i -> abs D_(i, i)))

-- a maximal linearly independent subset of a list of vectors
independentSubset = L -> (
    chosen := {};
    for v in L do if rank matrix(chosen | {v}) > #chosen then chosen = append(chosen, v);
    chosen)

tropicalDegree = method(Options => {RandomSeed => 0})
tropicalDegree(TropicalFan, List) := ZZ => o -> (T, u) -> (
    fn := "tropicalDegree";
    sys := checkDistortionArguments(fn, T, u);
    S := sumCones(T, sys);
    if #S == 0 then error(fn | ": trop(X) + rowspace(u~) has no cone of full dimension");
    sizes := apply(sys#"config", ui -> #ui);
    N1 := sum sizes;
    setRandomSeed o.RandomSeed;
    xi := apply(N1, i -> random(-10^6, 10^6) / 1000);
    ones := transpose matrix{toList(N1 : 1)};
    -- the lattices: of each cone of trop(X) (saturated in Z^(n+1), re-embedded) and of the row
    -- space of u~ (saturated)
    rsLattice := saturatedBasis transpose matrix distortionRowspace sys;
    starts := accumulate(plus, 0, sizes);
    reembedMatrix := M -> matrix apply(N1, i -> (
        g := position(starts, a -> a > i);
        apply(numcols M, l -> M_(g, l))));
    linBasis := independentSubset((first S)#1);
    total := 0;
    for K in S do (
        (rays, lin, m, j) := K;
        -- min convention: negate the cone (the lineality is symmetric)
        negRays := apply(rays, v -> -v);
        cols := independentSubset(negRays | linBasis);
        B := transpose matrix apply(cols, v -> apply(v, x -> x / 1));
        k := numcols B;
        -- the points s = B a of span K with s - xi in L are the vertices of {a : B a >= xi}:
        -- at a vertex exactly k of the coordinates of s - xi vanish (xi generic) and the others
        -- are positive, i.e. the minimum 0 of s - xi is attained k = c + 1 times
        P := polyhedronFromHData(-B, transpose matrix{apply(xi, x -> -x)});
        V := vertices P;
        if numcols V == 0 then continue;
        cone := coneOf(negRays, lin);
        C := T#"maximalCones"#j;
        latX := saturatedBasis transpose matrix(apply(C, i -> T#"rays"#i) | T#"lineality");
        lat := reembedMatrix latX | rsLattice | ones;
        for l to numcols V - 1 do (
            sv := flatten entries(B * V_{l});
            q := sv - xi;
            others := select(N1, i -> q#i != 0);
            if #others != N1 - k then error(fn | ": the random point xi is not generic (RandomSeed " | toString o.RandomSeed | "); try another RandomSeed");
            if not contains(cone, transpose matrix{sv}) then continue;
            E := if #others == 0 then map(ZZ^N1, ZZ^0, 0)
                else transpose matrix apply(others, i -> apply(N1, l -> if l == i then 1 else 0));
            total = total + m * latticeIndex(lat | E)));
    total)
