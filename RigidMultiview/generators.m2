-- generators.m2: explicit generators (Corollary 2, Theorem 7, Corollary 9), Conjecture 6, and
-- multidegrees of minimal generators grouped into symmetry classes.

constraintFor = (fn, A, o) -> constraintOver(fn, o.Constraint, ring first A)

-- Theorem 7 / Theorem 10: Q(cramer B_i^{j1k1}, cramer C_l^{j2k2}) for i, l in {1,2,3} and all
-- pairs {j1<k1}, {j2<k2}: 9 binomial(n,2)^2 polynomials of degree class (dd0..ee0..)
octicGenerators = method(Options => {Constraint => null, Rows => {1,2,3}})
octicGenerators List := List => o -> A -> (
    fn := "octicGenerators";
    A = checkGeneralPosition(fn, A);
    Q := constraintFor(fn, A, o);
    R := rigidRing(#A, CoefficientRing => ring first A);
    (U, V) := pointMatrices R;
    pairs := subsets(toList(1 .. #A), 2);
    flatten flatten flatten for p in pairs list for q in pairs list for i in o.Rows list for l in o.Rows list
        substituteConstraint(Q, cramerPoint(triangulationMatrix(A, p#0, p#1, U), i),
            cramerPoint(triangulationMatrix(A, q#0, q#1, V), l)))

-- T(X1, X2, Y1, Y2), the quadrilinear form with Q(X, Y) = T(X, X, Y, Y) symmetric in (X1, X2) and
-- in (Y1, Y2), evaluated through symmetric products: with c_(ab,cd) the coefficient of
-- X_a X_b Y_c Y_d (a <= b, c <= d) in Q and S[a,b] = (X1_a X2_b + X2_a X1_b) / 2,
-- T = sum c_(ab,cd) S[a,b] S'[c,d].  (Characteristic not 2.)
symmetricProducts = (X1, X2) -> apply(select(toList((0, 0) .. (3, 3)), p -> p#0 <= p#1),
    p -> (X1_(p#0, 0) * X2_(p#1, 0) + X2_(p#0, 0) * X1_(p#1, 0)) / 2)
constraintCoefficients = Q -> (
    T := ring Q;
    ab := select(toList((0, 0) .. (3, 3)), p -> p#0 <= p#1);
    matrix apply(ab, p -> apply(ab, r ->
        coefficient(T_(p#0) * T_(p#1) * T_(4 + r#0) * T_(4 + r#1), Q))))

-- (7), two cameras: T(cramer B_i, cramer B_j, cramer C_k, cramer C_l) for 1 <= i <= j <= 6 and
-- 1 <= k <= l <= 6 (441 polynomials of degree (2,2,2,2))
tensorOctics = method(Options => {Constraint => null})
tensorOctics List := List => o -> A -> (
    fn := "tensorOctics";
    A = checkGeneralPosition(fn, A);
    if #A != 2 then error(fn | ": (7) is stated for n = 2 cameras, got " | toString(#A));
    kk := ring first A;
    if char kk == 2 then error(fn | ": polarization needs a field of characteristic not 2");
    Q := constraintFor(fn, A, o);
    R := rigidRing(2, CoefficientRing => kk);
    (U, V) := pointMatrices R;
    Bs := apply(6, i -> cramerPoint(triangulationMatrix(A, 1, 2, U), i + 1));
    Cs := apply(6, i -> cramerPoint(triangulationMatrix(A, 1, 2, V), i + 1));
    ij := select(toList((0, 0) .. (5, 5)), p -> p#0 <= p#1);
    -- rows: the 21 pairs i <= j, columns: the 10 symmetric products; the u and v parts apart
    SB := matrix apply(ij, p -> symmetricProducts(Bs#(p#0), Bs#(p#1)));
    SC := matrix apply(ij, p -> symmetricProducts(Cs#(p#0), Cs#(p#1)));
    G := sub(constraintCoefficients Q, R);
    flatten entries (SB * G * transpose SC))

-- Corollary 9: the 16 polynomials Q(cramer B_i^{1a}, cramer C_k^{1b}), a, b in {2,3}, i, k in {1,2}
sixteenOctics = method(Options => {Constraint => null})
sixteenOctics List := List => o -> A -> (
    fn := "sixteenOctics";
    A = checkGeneralPosition(fn, A);
    if #A < 3 then error(fn | ": Corollary 9 needs n >= 3 cameras, got " | toString(#A));
    Q := constraintFor(fn, A, o);
    R := rigidRing(#A, CoefficientRing => ring first A);
    (U, V) := pointMatrices R;
    flatten flatten flatten for a in {2,3} list for b in {2,3} list for i in {1,2} list for k in {1,2} list
        substituteConstraint(Q, cramerPoint(triangulationMatrix(A, 1, a, U), i),
            cramerPoint(triangulationMatrix(A, 1, b, V), k)))

-- The cover in the proofs of Theorem 7 and Corollary 9: the Cramer points cramer B_i^{jk} for
-- the choices (j, k, i) have no common zero on V_A, i.e. I_A + (their coordinates) defines the
-- empty set in (P^2)^n: saturating by each factor's irrelevant ideal gives (1).  Corollary 9's
-- choices are B_1^12, B_2^12, B_1^13, B_2^13.
triangulationCover = method(Options => {CramerPoints => {(1,2,1), (1,2,2), (1,3,1), (1,3,2)}})
triangulationCover List := Boolean => o -> A -> (
    fn := "triangulationCover";
    A = checkGeneralPosition(fn, A);
    n := #A;
    if not all(o.CramerPoints, c -> instance(c, Sequence) and #c == 3 and all(c, x -> instance(x, ZZ))
            and c#0 != c#1 and min(c#0, c#1) >= 1 and max(c#0, c#1) <= n and c#2 >= 1 and c#2 <= 6) then
        error(fn | ": expected CramerPoints a list of triples (j, k, i), cameras 1 <= j != k <= " | toString n | ", row 1 <= i <= 6");
    I := multiviewIdeal A;
    S := ring I;
    U := pointMatrices S;
    C := I + ideal flatten apply(o.CramerPoints, c -> flatten entries cramerPoint(triangulationMatrix(A, c#0, c#1, U), c#2));
    blocks := apply(n, i -> ideal apply(3, j -> S_(3 * i + j)));
    fold((a, b) -> saturate(a, b), C, blocks) == 1)

-- I_A(u) + I_A(v) inside the rigid ring
multiviewSquare = method()
multiviewSquare List := Ideal => A -> (
    A = checkGeneralPosition("multiviewSquare", A);
    n := #A; kk := ring first A;
    R := rigidRing(n, CoefficientRing => kk);
    Iu := multiviewIdeal(A, CoefficientRing => kk, Variable => "u");
    Iv := multiviewIdeal(A, CoefficientRing => kk, Variable => "v");
    (map(R, ring Iu, take(gens R, 3 * n))) Iu + (map(R, ring Iv, drop(gens R, 3 * n))) Iv)

-- Theorem 7 / Corollary 9 by computation.  K = <gens> + I_A(u) + I_A(v) with gens the octics of
-- Theorem 7 ("Octics") or the 16 of Corollary 9 ("Sixteen").  If K is contained in J_A and
-- g^k lies in K for every minimal generator g of J_A, then J_A is contained in rad K, and since
-- J_A is prime, rad K = J_A: the polynomials cut out V(J_A) inside V_A x V_A (over the algebraic
-- closure of the coefficient field).  The computation runs in the normalized image coordinates
-- u' = M u of rigidMultiviewIdeal (a graded automorphism, so the powers that work are the same)
-- with the generators built from the given cameras and moved there; K's Groebner basis takes
-- under a second for n = 3 in those coordinates and much longer in the original ones.
--
-- Strategy => "Saturation": K' = K : B^infinity, saturated by the maximal ideal of each P^2
-- factor in turn (B the irrelevant ideal of (P^2)^(2n)).  K is contained in J_A, which is prime
-- and saturated, so K' is contained in J_A; if every minimal generator of J_A lies in K' then
-- K' = J_A, and V(K) = V(J_A) in (P^2)^(2n) -- Theorem 7's and Corollary 9's statement, which is
-- about the multiprojective variety.  (The affine cone of V(K) may have extra components where a
-- block vanishes: for Corollary 9 and n = 3, some generators of J_A are not in rad K at all.)
radicalGenerators = {"Octics", "Sixteen"}
RadicalCertificate = new Type of HashTable
RadicalCertificate.synonym = "radical certificate"
net RadicalCertificate := c -> net("RadicalCertificate: " | (if c#"certified" then "certified" else "not certified")
    | " (" | toString c#"generators" | " generators, "
    | (if c#"contained" then "contained in J_A" else "NOT contained in J_A") | ", "
    | (if c#"strategy" == "Saturation" then
          (if c#"missing" == 0 then "K : B^infinity = J_A" else toString c#"missing" | " generators of J_A outside K : B^infinity")
      else if c#"power" =!= null then "g^" | toString c#"power" | " in K for every generator g of J_A"
      else toString c#"missing" | " generators of J_A with no power in K") | ")")
radicalCertificate = method(Options => {Generators => "Octics", Constraint => null, MaxPower => 3,
        CoefficientRing => null, Strategy => "Powers"})
radicalCertificate List := HashTable => o -> A -> (
    fn := "radicalCertificate";
    if not member(o.Generators, radicalGenerators) then
        error(fn | ": unknown Generators " | toString o.Generators | "; expected \"Octics\" or \"Sixteen\"");
    if not member(o.Strategy, {"Powers", "Saturation"}) then
        error(fn | ": unknown Strategy " | toString o.Strategy | "; expected \"Powers\" or \"Saturation\"");
    if not (instance(o.MaxPower, ZZ) and o.MaxPower >= 1) then
        error(fn | ": expected MaxPower a positive integer, got " | toString o.MaxPower);
    A = checkGeneralPosition(fn, A);
    kk := if o.CoefficientRing === null then ring first A else o.CoefficientRing;
    A = apply(A, a -> cameraOver(fn, a, kk));
    if o.Generators == "Sixteen" and #A < 3 then
        error(fn | ": Corollary 9 needs n >= 3 cameras, got " | toString(#A));
    Jp := rigidMultiviewIdeal(A, Constraint => o.Constraint, ImageCoordinates => "Normalized");
    R := ring Jp;
    (N, M, Ap) := sparseNormalForm A;
    Minv := apply(M, inverse);
    H := if o.Generators == "Octics" then octicGenerators(A, Constraint => o.Constraint)
        else sixteenOctics(A, Constraint => o.Constraint);
    Hp := changeImageCoordinates(sub(matrix{H}, R), Minv | Minv);
    K := ideal Hp + sub(multiviewSquare Ap, R);
    contained := (gens K) % Jp == 0;
    if o.Strategy == "Saturation" then (
        Ks := fold((I, b) -> saturate(I, ideal apply(3, j -> R_(3 * b + j))), K, toList(0 .. 2 * #A - 1));
        missingS := #select(flatten entries gens Jp, g -> g % Ks != 0);
        return new RadicalCertificate from {
            "generators" => #H, "contained" => contained, "strategy" => "Saturation",
            "saturationEqualsJ" => contained and missingS == 0, "missing" => missingS,
            "certified" => contained and missingS == 0});
    missing := select(flatten entries gens Jp, g -> g % K != 0);
    k := 1;
    while #missing > 0 and k < o.MaxPower do (
        k = k + 1;
        missing = select(missing, g -> g^k % K != 0));
    new RadicalCertificate from {
        "generators" => #H, "strategy" => "Powers",
        "contained" => contained,
        "power" => if #missing == 0 then k else null,
        "missing" => #missing,
        "certified" => contained and #missing == 0})

-- Conjecture 6
conjecturedGeneratorCount = method()
conjecturedGeneratorCount ZZ := ZZ => n -> (
    if n < 2 then error("conjecturedGeneratorCount: expected n >= 2 cameras, got " | toString n);
    c := 4/9 * n^6 - 2/3 * n^5 + 1/36 * n^4 + 1/2 * n^3 + 1/36 * n^2 - 1/3 * n;
    if denominator c != 1 then error "conjecturedGeneratorCount: the formula is not an integer here";
    numerator c)

-- Symmetry classes of multidegrees d = (d_u | d_v) in Z^(2n).  The paper's classes are orbits
-- of (S_n x S_n) x| Z/2: the cameras may be permuted independently on the u and on the v
-- side, and u and v may be swapped.  (Only with independent permutations do the printed
-- classes and counts add up to 177 and 1176.)  The representative is the lexicographically
-- largest element of the orbit.
classRepresentative = d -> (
    n := #d // 2;
    a := rsort take(d, n); b := rsort drop(d, n);
    max(a | b, b | a))

classOrbit = d -> (
    n := #d // 2;
    us := unique permutations take(d, n); vs := unique permutations drop(d, n);
    unique flatten flatten {apply(us, a -> apply(vs, b -> a | b)), apply(us, a -> apply(vs, b -> b | a))})

-- the classes as a list of hash tables, printed as the paper prints them
MultidegreeClasses = new Type of List
MultidegreeClasses.synonym = "list of multidegree classes"
toString MultidegreeClasses := C -> demark(" ", apply(C, c -> "(" | concatenate apply(c#"class", toString) | "):"
    | toString c#"count"))
net MultidegreeClasses := C -> if #C == 0 then net "MultidegreeClasses{}" else
    stack apply(pack(6, toList C), row -> net demark("  ", apply(row, c ->
        "(" | concatenate apply(c#"class", toString) | "):" | toString c#"count")))

multidegreeClasses = method()
multidegreeClasses Ideal := MultidegreeClasses => J -> (
    if not J.cache#?MultidegreeClasses then
        J.cache#MultidegreeClasses = multidegreeClasses apply(flatten entries mingens J, degree);
    J.cache#MultidegreeClasses)
multidegreeClasses List := MultidegreeClasses => degs -> (
    if #degs == 0 then return new MultidegreeClasses from {};
    if any(degs, d -> #d % 2 != 0) then error "multidegreeClasses: expected multidegrees in Z^(2n)";
    T := tally degs;
    reps := unique apply(keys T, classRepresentative);
    reps = sort(reps, d -> {sum d, apply(d, x -> -x)});
    new MultidegreeClasses from apply(reps, r -> (
        orbit := classOrbit r;
        counts := apply(orbit, d -> if T#?d then T#d else 0);
        new HashTable from {"class" => r, "count" => (if T#?r then T#r else 0), "orbit" => #orbit,
            "total" => sum counts, "constant" => #unique counts == 1})))
