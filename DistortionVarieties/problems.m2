-- problems.m2: the minimal problems of Tables 1-3 (Section 5 for f+E+lambda, in general).
--
-- For a descriptor "left + X + right" the distortion variety X_[u] lives in coordinates
-- m_(ij,e) = lambda^e x_ij (the variables of distortionIdeal's ring).  A correspondence, U_1 in
-- the right camera and U_2 in the left one (the package's reading of (6): u^T x v, the right
-- camera acts on the columns), gives the linear form sum_(ij,e) c_(ij,e) m_(ij,e) with
-- c_(ij,e) the coefficient of lambda^e in a_i b_j, where a = (U_2, 1 + sum over the left
-- parameters p of lambda_p |U_2|^(2 pow p)) and b the same for U_1 and the right parameters.
-- k = dim X_[u] (projective) generic correspondences cut X_[u] to deg X_[u] points: the
-- minimal problem.  (The focal lengths are in X itself, G, G', G''; they need no coordinate.)

MinimalProblem = new Type of HashTable
MinimalProblem.synonym = "minimal problem"
net MinimalProblem := P -> net(P#"descriptor" | ": " | toString P#"points" | " correspondences, "
    | toString P#"degree" | " solutions (X_[u] in P^" | toString(numgens ring P#"ideal" - 1) | ")")
degree MinimalProblem := P -> P#"degree"
ideal MinimalProblem := P -> P#"ideal"

-- the coefficient rows of a correspondence, as polynomials in (u1, v1, u2, v2): (u1, v1) = U_1
-- (right camera), (u2, v2) = U_2 (left camera); one per variable of S, in S's order
correspondencePolynomials = (P, S) -> (
    D := distortionRingData S;
    params := P#"parameters";
    power := nm -> if match("^lambda", nm) then 1 else 2;
    u := local u; v := local v; l := local l;
    Q := QQ(monoid[u_1, v_1, u_2, v_2, l_1 .. l_(#params)]);
    (u1, v1, u2, v2) := toSequence take(gens Q, 4);
    lam := drop(gens Q, 4);
    third := (side, r2) -> 1 + sum(#params, k -> if member(params#k, side) then lam#k * r2^(power params#k) else 0_Q);
    a := {u2, v2, third(P#"left", u2^2 + v2^2)};
    b := {u1, v1, third(P#"right", u1^2 + v1^2)};
    Q4 := QQ(monoid[u_1, v_1, u_2, v_2]);
    toQ4 := map(Q4, Q, take(gens Q4, 4) | toList(#params : 0_Q4));
    -- the coefficient of lambda^e: contract by lambda^e, then lambda = 0 (toQ4)
    apply(D#"parametrization", ie -> (
        (i, e) := ie;
        toQ4 contract(product(#e, k -> lam#k^(e#k)), a#(i // 3) * b#(i % 3)))))

minimalProblem = method()
minimalProblem String := MinimalProblem => desc -> (
    fn := "minimalProblem";
    if not member(normalizeDescriptor desc, twoViewDescriptors) then
        error(fn | ": unknown descriptor " | format desc | "; expected one of " | demark(", ", twoViewDescriptors));
    d := normalizeDescriptor desc;
    P := parseDescriptor(fn, d);
    J := distortionIdeal(twoViewModel d, distortionConfiguration d);
    S := ring J;
    new MinimalProblem from {
        "descriptor" => d, "model" => P#"model", "ideal" => J,
        "points" => dim J - 1, "degree" => degree J,
        "left" => P#"left", "right" => P#"right", "parameters" => P#"parameters",
        "rows" => correspondencePolynomials(P, S)})

-- k random correspondences over ZZ/p: the instance's ideal in the affine chart of (26),
-- m = g_1 n_1 + ... + g_s n_s + n_(s+1), its data matrix and null space
randomInstance = method(Options => {RandomSeed => 1, CoefficientRing => ZZ/32003})
randomInstance MinimalProblem := HashTable => o -> P -> (
    fn := "randomInstance";
    kk := o.CoefficientRing;
    if not isFinitePrimeField kk then error(fn | ": expected CoefficientRing a finite prime field ZZ/p, got " | toString kk);
    setRandomSeed o.RandomSeed;
    J := P#"ideal";
    k := P#"points";
    n := numgens ring J;
    rows := P#"rows";
    Q4 := ring first rows;
    C := matrix apply(k, t -> (pt := apply(4, j -> random kk); apply(rows, f -> sub(sub(f, matrix{pt}), kk))));
    Nm := gens ker C;
    if numcols Nm != n - k then error(fn | ": the random correspondences are degenerate (null space of dimension "
        | toString numcols Nm | "); try another RandomSeed");
    Nm = Nm * random(kk^(numcols Nm), kk^(numcols Nm));
    g := getSymbol "g";
    T := kk(monoid[g_1 .. g_(n - k - 1)]);
    Sp := kk(monoid ring J);
    phi := map(T, Sp, flatten entries (sub(Nm, T) * transpose matrix{gens T | {1_T}}));
    G := apply(flatten entries mingens J, f -> phi sub(f, Sp));
    new HashTable from {"data" => C, "nullspace" => Nm, "polynomials" => G, "ideal" => ideal G})
