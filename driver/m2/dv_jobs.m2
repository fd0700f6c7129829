-- dv_jobs.m2: the job kinds of "Distortion Varieties" (see jobs.m2 for the protocol).
--
--   dv {"seeds": [1, 2], "eliminate": true, "tables": ["table1", ...]}: Tables 1-3 (one row
--     per descriptor, with the elimination check when "eliminate") and the examples ("examples"),
--     random examples for each seed;
--   dv_section {"descriptor": "lambda+E+lambda", "seed": 1, "field": 32003}: deg X_[u] as the
--     number of points on a random linear space of complementary dimension (sectionDegree);
--   dv_tropical {"model": "E", "symmetry": true, "seed": 0}: Table 4, the tropical variety of a
--     two-view model through gfan from a starting cone of its parametrization, with or without
--     its coordinate symmetries; the fan itself (rays, cones, multiplicities) so the store keeps it;
--   dv_tropical_degree {"descriptor": "F+lambda", "seed": 0}: deg X_[u] by the method after
--     Theorem 4.4 (tropicalDegree, xi drawn from the seed);
--   dv_theorem44 {"seed": 0}: Theorem 4.4 on Example 2.1's conic, lines and point and Example
--     4.1's conic: trop(X_[u]) directly and as trop(X) + rowspace(u~), and the degree both ways.
-- Nothing is copied from the paper; the comparison happens in the driver.

load (currentFileDirectory | "jobs.m2")
needsPackage("DistortionVarieties", FileName => repoRoot | "DistortionVarieties.m2");

timed = f -> (t := cpuTime(); r := f(); (r, ms(cpuTime() - t)))
genDegrees = J -> (
    T := tally apply(flatten entries gens J, g -> first degree g);
    new HashTable from apply(keys T, d -> toString d => T#d))

rowFor = (desc, eliminate) -> (
    X := twoViewModel desc;
    u := distortionConfiguration desc;
    (J, tIdeal) := timed(() -> distortionIdeal(X, u));
    (dformula, tDegree) := timed(() -> distortionDegree(X, u));
    row := new MutableHashTable from {
        "descriptor" => desc,
        "u" => u,
        "n" => numgens ring X - 1,
        "N" => numgens ring J - 1,
        "dim_X" => dim X - 1,
        "deg_X" => degree X,
        "gens_X" => genDegrees X,
        "dim_Xu" => dim J - 1,
        "deg_Xu" => degree J,
        "deg_Xu_theorem32" => dformula,
        "degree_bound" => degreeBound(X, u),
        "gens_Xu" => genDegrees J,
        "ms_ideal" => tIdeal,
        "ms_degree_formula" => tDegree};
    if eliminate then (
        (K, tElim) := timed(() -> distortionIdeal(X, u, Strategy => "Eliminate"));
        row#"ideal_equals_eliminated" = (K == J);
        row#"deg_Xu_eliminated" = degree K;
        row#"ms_eliminate" = tElim);
    if instance(first u, ZZ) then row#"attains_bound" = attainsDegreeBound(X, u);
    new HashTable from row)

descriptorsOf = t -> (
    if t == "table1" then take(twoViewDescriptors, 9)
    else if t == "table2" then take(drop(twoViewDescriptors, 9), 4)
    else if t == "table3" then drop(twoViewDescriptors, 13)
    else {});

modelOf = desc -> (
    I := twoViewModel desc;
    first select(twoViewModelNames, nm -> twoViewModel nm === I))

dvJob = spec -> (
    seeds := spec#"seeds";
    for s in seeds do if not instance(s, ZZ) then error("dv_jobs: seeds must be integers, got " | toString s);
    withElimination := field(spec, "eliminate", true);
    wanted := field(spec, "tables", {"table1", "table2", "table3", "examples"});
    result := new MutableHashTable from {"seeds" => seeds};
    for t in {"table1", "table2", "table3"} do if member(t, wanted) then (
        stderr << "dv_jobs: " << t << endl;
        result#t = new HashTable from apply(descriptorsOf t, desc -> (
            stderr << "  " << desc << endl;
            r := rowFor(desc, withElimination);
            desc => merge(r, new HashTable from {"model" => modelOf desc}, (a, b) -> b))));

    -- Table 3 with the exponent sets u_33 exactly as printed in (22) (a variant, see the report)
    if member("table3", wanted) then (
        printed := u -> apply(u, ui -> if #ui == 9 then
            {{0,0,0,0},{1,0,0,0},{0,1,0,0},{0,0,1,0},{0,0,0,1},{1,0,1,0},{1,0,0,1},{0,1,1,0},{0,1,0,1}} else ui);
        result#"table3_printed_u33" = new HashTable from apply(descriptorsOf "table3", desc -> (
            X := twoViewModel desc; u := printed distortionConfiguration desc;
            desc => new HashTable from {"u" => u, "deg_Xu" => distortionDegree(X, u),
                "iterated" => isIteratedConfiguration u})));

    if member("examples", wanted) then (
        stderr << "dv_jobs: examples" << endl;
        ex := new MutableHashTable;
        -- Example 2.1: u = (1,2,3); random curves of degree d, special lines, points
        R := QQ[a,b,c]; u := {1,2,3};
        S := scrollIdeal(R, u);
        ex#"2.1" = new HashTable from {
            "scroll_dim" => dim S - 1, "scroll_deg" => degree S, "scroll_gens" => numgens S,
            "curves" => new HashTable from apply(seeds, s -> toString s => (
                setRandomSeed s;
                new HashTable from apply({2, 3, 4}, d -> (
                    J := distortionIdeal(ideal random(d, R), u);
                    toString d => new HashTable from {"deg_Xu" => degree J, "dim_Xu" => dim J - 1,
                        "gens_Xu" => genDegrees J})))),
            "line_lambda_nonzero" => degree distortionIdeal(ideal(2*a + 3*b + 5*c), u),
            "line_lambda_zero" => degree distortionIdeal(ideal(3*b + 5*c), u),
            "line_lambda_mu_zero" => degree distortionIdeal(ideal(c), u),
            "point_general" => degree distortionIdeal(ideal(b - 2*a, c - 3*a), u),
            "point_in_V(c)" => degree distortionIdeal(ideal(b - 2*a, c), u)};
        -- Example 2.3: the quintic (12) of G, as a list of terms [coefficient, {variable: exponent}]
        Gm := twoViewModel "G";
        quintic := first select(flatten entries gens Gm, g -> first degree g == 5);
        ex#"2.3" = new HashTable from {"quintic_terms" => apply(listForm quintic, (e, c) -> {lift(c, ZZ),
            new HashTable from apply(select(#e, j -> e#j > 0), j -> substring(1, toString (ring Gm)_j) => e#j)})};
        -- Example 2.5: the scroll S_v
        Rv := ring twoViewModel "F";
        Sv := scrollIdeal(Rv, distortionConfiguration "F+lambda");
        ex#"2.5" = new HashTable from {"scroll_codim" => codim Sv, "scroll_deg" => degree Sv};
        -- matrix (13)
        use Rv;
        M13 := matrix{{x11,x12,x13,x21*x31+x22*x32+x23*x33},{x21,x22,x23,-x11*x31-x12*x32-x13*x33},{x31,x32,x33,0}};
        ex#"2.4" = new HashTable from {
            "matrix13_equals_Gprime" => minors(3, M13) == twoViewModel "G'",
            "matrix13_equals_Gsecond" => minors(3, M13) == twoViewModel "G''",
            "matrix13_dim" => dim minors(3, M13) - 1, "matrix13_deg" => degree minors(3, M13)};
        -- Example 3.5
        ex#"3.5" = new HashTable from {"deg_Xu" => distortionDegree(twoViewModel "E", {0,0,1,0,0,1,1,1,2})};
        -- Examples 3.8 and 3.9
        use R;
        D := distort(a^6 + a^2*b^2*c^2, u);
        A := distort(a^3*b^2*c^2, u, ScrollOrder => "AntiDiagonal");
        Dg := distort(a^3*b^2*c^2, u);
        ex#"3.8" = new HashTable from {"count" => #A,
            "antidiagonal" => apply(A, toString), "diagonal" => apply(Dg, toString)};
        Sd := ring first D; use Sd;
        -- the monomials exactly as printed in Examples 3.8 and 3.9
        printed38 := {a_0^3*b_0^2*c_0^2, a_0^3*b_0^2*c_0*c_1, a_0^3*b_0^2*c_0*c_2, a_0^3*b_0^2*c_0*c_3,
            a_0^3*b_0^2*c_1*c_3, a_0^3*b_0^2*c_2*c_3, a_0^3*b_0^2*c_2^2, a_0^3*b_0*b_1*c_3^2,
            a_0^3*b_0*b_2*c_3^2, a_0^3*b_1*b_2*c_3^2, a_0^3*b_2^2*c_3^2, a_0^2*a_1*b_2^2*c_3^2,
            a_0*a_1^2*b_2^2*c_3^2, a_1^3*b_2^2*c_3^2};
        ex#"3.8" = merge(ex#"3.8", new HashTable from {
            "diagonal_equals_printed" => Dg == printed38,
            "antidiagonal_equals_printed" => A == printed38,
            "diagonal_positions_matching_printed" => #select(14, k -> Dg#k == printed38#k),
            "antidiagonal_positions_matching_printed" => #select(14, k -> A#k == printed38#k),
            "printed_in_initial_ideal_19" => #select(printed38, m -> any({a_0*b_1, a_0*b_2, a_0*c_1, a_0*c_2, a_0*c_3,
                b_0*b_2, b_0*c_1, b_0*c_2, b_0*c_3, b_1*c_1, b_1*c_2, b_1*c_3, c_0*c_2, c_0*c_3, c_1*c_3}, g -> m % g == 0))},
            (x, y) -> y);
        ex#"3.9" = new HashTable from {
            "equals_printed" => {D#0, D#1, D#5, D#6} == {a_0^6 + a_0^2*b_0^2*c_0^2, a_0^5*a_1 + a_0*a_1*b_0^2*c_0^2,
                a_0*a_1^5 + a_1^2*b_1*b_2*c_0^2, a_1^6 + a_1^2*b_2^2*c_0^2},
            "count" => #D};
        -- Example 1.1: the 15 minors of (2) and the three cubics (3), in the paper's names
        Fx := twoViewModel "F";
        J11 := distortionIdeal(Fx, distortionConfiguration "lambda+F+lambda");
        use ring J11;
        X11 := x11_0; X12 := x12_0; X13 := x13_0; X21 := x21_0; X22 := x22_0; X23 := x23_0;
        X31 := x31_0; X32 := x32_0; X33 := x33_0;
        Y13 := x13_1; Y23 := x23_1; Y31 := x31_1; Y32 := x32_1; Y33 := x33_1; Z33 := x33_2;
        printed11 := minors(2, matrix{{X13,X23,X31,X32,X33,Y33},{Y13,Y23,Y31,Y32,Y33,Z33}}) + ideal(
            X11*X22*X33 - X11*X23*X32 - X12*X21*X33 + X12*X23*X31 + X13*X21*X32 - X13*X22*X31,
            X13*X22*Y31 - X12*X23*Y31 - X13*X21*Y32 + X11*X23*Y32 + X12*X21*Y33 - X11*X22*Y33,
            X22*Y13*Y31 - X12*Y23*Y31 - X21*Y13*Y32 + X11*Y23*Y32 + X12*X21*Z33 - X11*X22*Z33);
        ex#"1.1" = new HashTable from {"equals_printed" => J11 == printed11};
        -- Example 3.12: two random quartic surfaces in P^3, u = (2,3,4,4)
        P3 := QQ[x_0..x_3];
        ex#"3.12" = new HashTable from apply(seeds, s -> toString s => (
            setRandomSeed s;
            I := ideal(random(4, P3), random(4, P3));
            M := weightedInitialIdeal(I, {2,3,4,4});
            J := distortionIdeal(I, {2,3,4,4});
            new HashTable from {
                "initial_gens" => numgens M,
                "initial_max_degree" => max apply(flatten entries gens M, g -> first degree g),
                "gens_Xu" => numgens J,
                "max_degree_Xu" => max apply(flatten entries gens J, g -> first degree g),
                "N" => numgens ring J - 1,
                "deg_Xu" => degree J}));
        -- Example 4.1
        T := QQ[x,y,z];
        U := {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}};
        K := distortionIdeal(ideal(x^2 + y^2 - z^2), U);
        Sk := ring K; use Sk;
        printed41 := ideal(x_(0,0)*y_(0,0)*z_(2,2) - x_(0,1)*y_(1,0)*z_(1,1),
            x_(0,0)^2*z_(2,2)^2 + y_(0,0)^2*z_(2,2)^2 - z_(1,1)^4,
            x_(0,0)^2*x_(0,1)*y_(1,0)*z_(2,2) + x_(0,1)*y_(0,0)^2*y_(1,0)*z_(2,2) - x_(0,0)*y_(0,0)*z_(1,1)^3,
            x_(0,0)^2*x_(0,1)^2*y_(1,0)^2 + x_(0,1)^2*y_(0,0)^2*y_(1,0)^2 - x_(0,0)^2*y_(0,0)^2*z_(1,1)^2);
        ex#"4.1" = new HashTable from {"dim_Xu" => dim K - 1, "deg_Xu" => degree K, "gens" => numgens K,
            "equals_printed" => K == printed41,
            "cayley_equals_printed" => cayleyIdeal(T, U) == ideal(x_(0,0)*y_(0,0)*z_(2,2) - x_(0,1)*y_(1,0)*z_(1,1))};
        -- Section 4.1: the Cayley variety of (21)
        C := cayleyIdeal distortionConfiguration "lambda1+F+lambda2";
        ex#"4.1_cayley21" = new HashTable from {"N" => numgens ring C - 1, "dim" => dim C - 1, "deg" => degree C,
            "gens" => genDegrees C};
        C4 := cayleyIdeal distortionConfiguration "lambda1mu1+F+lambda2mu2";
        ex#"4.1_cayley22" = new HashTable from {"N" => numgens ring C4 - 1, "gens" => genDegrees C4};
        ex#"4.3" = new HashTable from {"steps" => iteratedSteps distortionConfiguration "lambda1+F+lambda2"};
        result#"examples" = new HashTable from ex);
    new HashTable from result)

checkDescriptor = desc -> if not (instance(desc, String) and member(desc, twoViewDescriptors)) then
    error("dv_jobs: unknown descriptor " | toString desc | "; expected one of " | demark(", ", twoViewDescriptors))

sectionJob = spec -> (
    desc := spec#"descriptor"; p := spec#"field";
    checkDescriptor desc;
    if not (instance(p, ZZ) and p > 1 and isPrime p) then error("dv_jobs: field must be a prime, got " | toString p);
    J := distortionIdeal(twoViewModel desc, distortionConfiguration desc);
    (d, t) := timed(() -> sectionDegree(J, RandomSeed => spec#"seed", CoefficientRing => ZZ/p));
    new HashTable from {"deg_Xu_section" => d, "ms" => t})

gfanProgramVersion = () -> (select(lines (runProgram(findProgram("gfan", "gfan _version"), "_version"))#"output",
    l -> match("^gfan[0-9]", l)))#0
-- a tropical job's result with the gfan version and its wall time
withGfan = f -> spec -> (
    if not instance(spec#"seed", ZZ) then error("dv_jobs: seed must be an integer, got " | toString spec#"seed");
    t0 := currentTime();
    merge(f spec, new HashTable from {"gfan_version" => gfanProgramVersion(), "seconds" => currentTime() - t0}, (x, y) -> y))

tropicalJob = spec -> (
    nm := spec#"model";
    if not (instance(nm, String) and member(nm, twoViewModelNames)) then
        error("dv_jobs: unknown model " | toString nm | "; expected one of " | demark(", ", twoViewModelNames));
    I := twoViewModel nm;
    S := if spec#"symmetry" then coordinateSymmetries I else {};
    T := tropicalFan(I, Parametrization => twoViewParametrization nm, Symmetry => S, RandomSeed => spec#"seed");
    s := tropicalSummary T;
    new HashTable from {"model" => nm,
        "dim" => s#"dim", "lineality" => s#"lineality", "f_vector" => s#"fVector",
        "multiplicities" => new HashTable from apply(pairs s#"multiplicities", (m, c) -> toString m => c),
        "symmetries" => #S, "rays" => T#"rays", "lineality_space" => T#"lineality",
        "maximal_cones" => T#"maximalCones", "cone_multiplicities" => T#"multiplicities"})

tropicalDegreeJob = spec -> (
    desc := spec#"descriptor";
    checkDescriptor desc;
    X := twoViewModel desc;
    TX := tropicalFan(X, Symmetry => coordinateSymmetries X);
    new HashTable from {"descriptor" => desc,
        "deg_Xu_tropical" => tropicalDegree(TX, distortionConfiguration desc, RandomSeed => spec#"seed")})

theorem44Job = spec -> (
    R := QQ[a, b, c];
    ex := {("conic21", ideal(a^2 + b^2 - c^2), {1, 2, 3}),
           ("line21", ideal(a + 2*b + 3*c), {1, 2, 3}),
           ("line21_lambda0", ideal(b + 2*c), {1, 2, 3}),
           ("point21", ideal(a - 2*c, b - 3*c), {1, 2, 3}),
           ("conic41", ideal(a^2 + b^2 - c^2), {{{0,0},{0,1}}, {{0,0},{1,0}}, {{2,2},{1,1}}})};
    new HashTable from {"examples" => new HashTable from apply(ex, (name, Xi, u) -> (
        Ti := tropicalFan Xi;
        Ji := distortionIdeal(Xi, u);
        Tu := tropicalFan Ji;
        chk := tropicalDistortionCheck(Ti, Tu, u);
        name => new HashTable from {"agree" => chk#"agree", "dim" => chk#"dimDirect",
            "deg_groebner" => degree Ji, "deg_tropical" => tropicalDegree(Ti, u, RandomSeed => spec#"seed")}))})

runJobs new HashTable from {"dv" => dvJob, "dv_section" => sectionJob, "dv_tropical" => withGfan tropicalJob,
    "dv_tropical_degree" => withGfan tropicalDegreeJob, "dv_theorem44" => withGfan theorem44Job}
