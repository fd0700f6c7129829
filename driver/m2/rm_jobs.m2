-- rm_jobs.m2: the job kinds of "Rigid Multiview Varieties" (see jobs.m2 for the protocol).
--
--   rm {"n": 3, "seed": 1, "field": 32003, "options": {...}}: the cameras
--     randomCameras(n, RandomSeed => seed) over ZZ/field (QQ for field 0), J_A, its minimal
--     generators by multidegree and by class; for n = 2 also the Betti table, multidegree,
--     Corollary 2, Theorem 7, (7) and Remark 5.  Options: "strategy" (rigidMultiviewIdeal's
--     Strategy, default "TwoStage"), "integer_cameras" (draw integer cameras as over QQ and
--     reduce them mod p), "remark5_ugb" (n = 2: Remark 5's universal Groebner basis through gfan),
--     and for n = 3 "betti3", "theorem7", "corollary9".
--   rm_section4 {"seed": 1, "field": 32003, "parts": [...]}: the parts of Section 4 asked for,
--     for randomCameras(2, RandomSeed => seed): "example14", "corollary13_world", "corollary13",
--     "proposition12".
-- Nothing is copied from the paper; the comparison happens in the driver.

load (currentFileDirectory | "jobs.m2")
needsPackage("RigidMultiview", FileName => repoRoot | "RigidMultiview.m2");

degreeString = d -> concatenate apply(d, toString)
fieldOf = spec -> (p := field(spec, "field", 32003); if p == 0 then QQ else ZZ/p)

bettiData = C -> (
    B := betti C;
    -- totals per homological degree, and the Macaulay2 table: row = total degree - column
    L := max apply(keys B, k -> k#0);
    totals := apply(L + 1, i -> sum apply(select(keys B, k -> k#0 == i), k -> B#k));
    rows := new MutableHashTable;
    for k in keys B do (
        r := toString(k#2 - k#0);
        if not rows#?r then rows#r = new MutableHashTable;
        rows#r#(toString k#0) = (if rows#r#?(toString k#0) then rows#r#(toString k#0) else 0) + B#k);
    new HashTable from {"totals" => totals,
        "rows" => new HashTable from apply(keys rows, r -> r => new HashTable from rows#r),
        "multigraded" => new HashTable from apply(keys B, k -> (toString k#0 | ":" | degreeString k#1) => B#k)})

classesData = J -> (
    C := multidegreeClasses J;
    new HashTable from {
        "string" => toString C,
        "counts" => new HashTable from apply(C, c -> degreeString c#"class" => c#"count"),
        "constant_on_orbits" => all(C, c -> c#"constant"),
        "orbit_totals" => new HashTable from apply(C, c -> degreeString c#"class" => c#"total")})

-- "power" is left out when no power up to MaxPower worked
certificateData = c -> new HashTable from select(pairs c, kv -> kv#1 =!= null)

byTotalDegree = J -> (
    T := tally apply(degrees J, d -> sum d);
    new HashTable from apply(keys T, d -> toString d => T#d))

camerasFor = (spec, n, kk) -> (
    s := spec#"seed";
    if option(spec, "integer_cameras", false)
    then apply(randomCameras(n, RandomSeed => s), a -> sub(a, kk))
    else randomCameras(n, RandomSeed => s, CoefficientRing => kk))

-- J_A and what every n gets.  The invariants do not change under the image coordinate change,
-- so the ideal is kept in the normalized coordinates for n >= 3 (as in the paper).
idealRow = (A, strategy) -> (
    n := #A;
    coords := if n == 2 then "Original" else "Normalized";
    t0 := cpuTime();
    J := rigidMultiviewIdeal(A, ImageCoordinates => coords, Strategy => strategy);
    tJ := cpuTime() - t0;
    -- "Triples" certifies its answer with a Groebner basis whose leading terms give the
    -- codimension (codim J would compute another basis)
    cert := if J.cache#?"rigidCertificate" then J.cache#"rigidCertificate";
    row := new MutableHashTable from {
        "coordinates" => coords, "num_gens" => numgens J, "ms_ideal" => ms tJ, "strategy" => strategy,
        "codim" => if cert =!= null then cert#"codim" else codim J, "by_total_degree" => byTotalDegree J,
        "classes" => classesData J, "num_classes" => #multidegreeClasses J,
        "conjecture6" => conjecturedGeneratorCount n};
    if cert =!= null then row#"certificate" = new HashTable from apply(cert#"checks", c -> c#0 => c#1);
    (J, row))

-- n = 2: resolution, multidegree, Corollary 2, Theorem 7, (7), the strategies, Remark 5's basis
twoCameraResults = (A, J) -> (
    C := res J;
    M := multidegree J;
    -- (7): the 441 polynomials T(B_i, B_j, C_k, C_l), their span, and its image modulo the
    -- (2,2,2,2) part of I_A(u) + I_A(v)
    P7 := tensorOctics A;
    G := gens gb J;
    new HashTable from {
        "betti" => bettiData C, "pdim" => length C, "cohen_macaulay" => (length C == codim J),
        "last_syzygy_degrees" => apply(degrees C_(length C), degreeString),
        -- the coefficients by exponent vector in (u_1, u_2, v_1, v_2), e.g. "2010" for u_1^2 v_1
        "multidegree_coefficients" => new HashTable from apply(terms M, m ->
            concatenate apply(first exponents m, toString) => lift(leadCoefficient m, ZZ)),
        "multidegree_terms" => #terms M, "multidegree" => toString M,
        "corollary2" => (J == multiviewSquare A + ideal octicGenerators A),
        "theorem7" => certificateData radicalCertificate A,
        "eq7" => new HashTable from {"distinct" => #unique select(P7, f -> f != 0),
            "span" => rank last coefficients matrix{P7},
            "modulo_multiview" => rank last coefficients(matrix{P7} % multiviewSquare A),
            "in_J" => (matrix{P7} % J == 0)},
        "sparse_equals_eliminate" => (J == rigidMultiviewIdeal(A, Strategy => "Eliminate")),
        "remark5_gb_is_minimal" => (numcols G == numgens J),
        "remark5_gb_degrees" => sort apply(flatten entries G, g -> degreeString degree g)})

-- Remark 5's universal Groebner basis through gfan; swapping u and v fixes J_A, so gfan lists
-- one basis per orbit of that swap
remark5Results = J -> (
    t0 := cpuTime();
    U := groebnerFanDegrees(J, Symmetry => {toList(6 .. 11) | toList(0 .. 5)});
    new HashTable from {
        "remark5_ugb" => new HashTable from {"bases" => U#"bases", "leading_monomials" => U#"leadingMonomials",
            "degrees" => sort apply(U#"degrees", degreeString)},
        "ms_remark5_ugb" => ms(cpuTime() - t0)})

-- Theorem 7 for n = 3 by the power certificate of radicalCertificate
theorem7Results = A -> (
    t0 := cpuTime();
    c := certificateData radicalCertificate A;
    new HashTable from {"theorem7" => c, "ms_theorem7" => ms(cpuTime() - t0)})

-- Corollary 9: the 16 octics lie in J_A, K : B^infinity = J_A (the power certificate does not
-- apply: some generators of J_A are not in rad K, because of components of the affine cone where
-- a block vanishes), and the cover of the paper's proof (every point of V_A is triangulated by
-- B_1^12, B_2^12, B_1^13 or B_2^13)
corollary9Results = A -> (
    t0 := cpuTime();
    c9 := radicalCertificate(A, Generators => "Sixteen", Strategy => "Saturation");
    new HashTable from {
        "corollary9" => merge(c9, new HashTable from {"cover" => triangulationCover A}, (a, b) -> b),
        "ms_corollary9" => ms(cpuTime() - t0)})

-- Table 1, the Betti table in the total degree: minimalBetti (Schreyer's nonminimal resolution,
-- then minimalization) needs the standard grading; res in the Z^6 grading runs out of time
betti3Results = J -> (
    t0 := cpuTime();
    Rz := (coefficientRing ring J)(monoid[gens ring J]);
    b := bettiData minimalBetti sub(J, Rz);
    new HashTable from {"betti" => b, "ms_betti" => ms(cpuTime() - t0)})

rmJob = spec -> (
    n := spec#"n";
    if not (instance(n, ZZ) and n >= 2) then error("rm_jobs: n must be an integer >= 2, got " | toString n);
    stderr << "rm_jobs: n = " << n << ", seed " << spec#"seed" << endl;
    A := camerasFor(spec, n, fieldOf spec);
    (J, row) := idealRow(A, option(spec, "strategy", "TwoStage"));
    row#"seed" = spec#"seed";
    parts := {};
    if n == 2 then parts = append(parts, twoCameraResults(A, J));
    if n == 2 and option(spec, "remark5_ugb", false) then parts = append(parts, remark5Results J);
    if n == 3 and option(spec, "theorem7", false) then parts = append(parts, theorem7Results A);
    if n == 3 and option(spec, "corollary9", false) then parts = append(parts, corollary9Results A);
    if n == 3 and option(spec, "betti3", false) then parts = append(parts, betti3Results J);
    fold((a, b) -> merge(a, b, (x, y) -> y), new HashTable from row, parts))

degreeTally = I -> (T := tally apply(degrees I, degreeString); new HashTable from apply(keys T, k -> k => T#k))

-- Example 14's Sym_2(V_A) by elimination; the unlabeled rigid variety's new generators come
-- from interpolation (kind rm_interp): its elimination did not finish in 15 minutes
example14 = A -> (
    Sym2 := unlabeledImage multiviewSquare A;
    new HashTable from {"sym2_gens" => numgens Sym2, "sym2_degrees" => degreeTally Sym2})

-- the world variety V(Q12, Q13, Q23) in the affine chart X_(p,3) = 1, over the field;
-- (1,1,4) and (1,4,9) are squared distances with d12 + d13 = d23, i.e. (11) holds
corollary13World = kk -> new HashTable from apply({{1,1,1}, {1,1,4}, {1,4,9}}, d -> (
    C := triangleConstraints(d, CoefficientRing => kk);
    W := ring first C;
    I := ideal C + ideal(W_3 - 1, W_7 - 1, W_11 - 1);
    concatenate apply(d, toString) => new HashTable from {"dim" => dim I,
        "component_dims" => apply(decompose I, P -> dim P)}))

-- the dimension of the image of V(Q12, Q13, Q23) under psi_A, certified per component by
-- imageDimension (rank of the differential at a smooth rational point = component dimension).
-- Over ZZ/32009: with (11) the variety splits over Q(i) into two components, which have
-- rational points only where -1 is a square (p = 1 mod 4; 32003 is 3 mod 4)
corollary13 = seed -> (
    k13 := ZZ/32009;
    A13 := randomCameras(2, RandomSeed => seed, CoefficientRing => k13);
    new HashTable from apply({{1,1,1}, {1,1,4}}, d -> (
        comps := imageDimension(A13, triangleConstraints(d, CoefficientRing => k13));
        concatenate apply(d, toString) => new HashTable from {
            "dim" => max apply(comps, c -> if c#"certified" then c#"rank" else -1),
            "certified" => all(comps, c -> c#"certified"),
            "component_dims" => apply(comps, c -> c#"componentDim"), "field" => "ZZ/32009"})))

proposition12 = (A, kk) -> (
    x := local x;
    Wc := kk[x_1 .. x_16];
    K := multiPointIdeal(A, {det matrix apply(4, p -> apply(4, k -> Wc_(4 * p + k)))});
    D := coplanarDeterminants A;
    R := ring K;
    bil := ideal apply(4, p -> det triangulationMatrix(A, 1, 2,
        fold((a, b) -> a | b, apply(2, i -> transpose matrix{apply(3, j -> R_(3 * (2 * p + i) + j))}))));
    new HashTable from {"gens" => numgens K, "degrees" => degreeTally K,
        "generated_by_16_and_bilinear" => (K == bil + ideal apply(D, d -> sub(d, R))),
        "dim" => dim K - 8})

section4Parts = {"example14", "corollary13_world", "corollary13", "proposition12"}
section4Job = spec -> (
    kk := fieldOf spec; s := spec#"seed";
    for part in spec#"parts" do if not member(part, section4Parts) then
        error("rm_jobs: unknown part " | toString part | " of Section 4; expected one of " | demark(", ", section4Parts));
    A := randomCameras(2, RandomSeed => s, CoefficientRing => kk);
    compute := new HashTable from {
        "example14" => () -> example14 A, "corollary13_world" => () -> corollary13World kk,
        "corollary13" => () -> corollary13 s, "proposition12" => () -> proposition12(A, kk)};
    new HashTable from ({"seed" => s} | apply(spec#"parts", part -> (
        stderr << "rm_jobs: Section 4, " << part << endl;
        part => compute#part()))))

runJobs new HashTable from {"rm" => rmJob, "rm_section4" => section4Job}
