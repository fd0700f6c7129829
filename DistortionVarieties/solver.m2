-- solver.m2: Section 5, the f+E+lambda minimal problem, off-line part.
--
-- G''_[v] (dimension 7, degree 23 in P^11) is cut out by the 3x3 minors of the matrix (25) and
-- the 2x2 minors of its last two columns; minimally by ten polynomials of degrees
-- 2,2,2,3,3,4,4,4,4,4.  Seven correspondences give a 7x12 system C m = 0; with a basis n_1..n_5
-- of its null space, m = g_1 n_1 + ... + g_4 n_4 + n_5 (26) turns the generators into ten
-- polynomials in g_1..g_4 with 23 solutions.  For random data over ZZ/p the standard monomials
-- B (grevlex) and an elimination template are computed: the f_i times all monomials of degree
-- <= 5 - d_i (160 rows over the 126 monomials of degree <= 5), then rows are removed greedily
-- while the template still reduces every monomial of g_a B outside B (the set R) to B.  The
-- columns are ordered E (the other monomials that occur), R, B.  On-line, any vector y with
-- y A_E = 0 gives a relation y A_R R + y A_B B = 0; the left null space of A_E has dimension
-- |R| exactly when rank [A_E | A_R] = rank A_E + |R| (the condition kept during the removal),
-- and then the normal forms of R, hence the action matrix of g_a on B, follow.

-- m = (x11, x12, x13, y13, x21, x22, x23, y23, x31, x32, x33, y33), the order of Section 5
fELambdaRing = memoize (kk -> (
    x := getSymbol "x"; y := getSymbol "y";
    kk(monoid[x_(1,1), x_(1,2), x_(1,3), y_(1,3), x_(2,1), x_(2,2), x_(2,3), y_(2,3),
              x_(3,1), x_(3,2), x_(3,3), y_(3,3)])))

fELambdaMatrix = method(Options => {CoefficientRing => QQ})
installMethod(fELambdaMatrix, o -> () -> (
    S := fELambdaRing o.CoefficientRing;
    (x11, x12, x13, y13, x21, x22, x23, y23, x31, x32, x33, y33) := toSequence gens S;
    matrix{{x11, x12, x21*x31 + x22*x32 + x23*x33, x13, y13},
           {x21, x22, -x11*x31 - x12*x32 - x13*x33, x23, y23},
           {x31, x32, 0, x33, y33}}))

-- the ten minimal generators, sorted by degree
fELambdaGenerators = method(Options => {CoefficientRing => QQ})
installMethod(fELambdaGenerators, o -> () -> (
    M := fELambdaMatrix(CoefficientRing => o.CoefficientRing);
    I := minors(3, M) + minors(2, M_{3, 4});
    sort(flatten entries mingens I, f -> (first degree f, f))))

-- the coefficient row c(U_1, U_2) of (9), for a correspondence {u1, v1, u2, v2}: (u1, v1) is the
-- point in the distorted camera (it enters through (u1, v1, 1, u1^2 + v1^2), the lift by the
-- column y_i3 = lambda x_i3), (u2, v2) the point in the camera with unknown focal length (the row
-- side of (u2, v2, 1)^T F)
correspondenceRow = p -> (
    (u1, v1, u2, v2) := toSequence p;
    n1 := u1^2 + v1^2;
    {u2*u1, u2*v1, u2, u2*n1, v2*u1, v2*v1, v2, v2*n1, u1, v1, 1_(ring u1), n1})

fELambdaTemplate = method(Options => {RandomSeed => 1, CoefficientRing => ZZ/30011, ActionVariable => 4})
installMethod(fELambdaTemplate, o -> () -> (
    fn := "fELambdaTemplate";
    kk := o.CoefficientRing;
    if not isFinitePrimeField kk then error(fn | ": expected CoefficientRing a finite prime field ZZ/p, got " | toString kk);
    a := o.ActionVariable;
    if not member(a, {1, 2, 3, 4}) then error(fn | ": expected ActionVariable 1, 2, 3 or 4, got " | toString a);
    setRandomSeed o.RandomSeed;
    -- the generators over QQ (integer coefficients), reduced mod p term by term: the same ten
    -- polynomials as exported, whatever mingens would choose over ZZ/p
    GQ := fELambdaGenerators();
    Sp := fELambdaRing kk;
    G := apply(GQ, f -> sum(terms f, t -> (numerator leadCoefficient t) * Sp_(first exponents t)));
    C := matrix apply(7, k -> correspondenceRow apply(4, j -> random kk));
    -- a generic basis of the null space (ker gives an echelon basis, whose zeros would make
    -- the template's structure special; on-line the basis comes from an SVD)
    Nm := gens ker C;
    Nm = Nm * random(kk^(numcols Nm), kk^(numcols Nm));
    if numcols Nm != 5 or rank Nm != 5 then error(fn | ": the random data are degenerate (null space of dimension " | toString numcols Nm | "); try another RandomSeed");
    g := getSymbol "g";
    T := kk(monoid[g_1 .. g_4]);
    phi := map(T, ring first G, flatten entries (sub(Nm, T) * transpose matrix{gens T | {1_T}}));
    F := apply(G, f -> phi f);
    J := ideal F;
    if dim J != 0 or degree J != 23 then error(fn | ": the random data are degenerate (dim " | toString dim J | ", degree " | toString degree J | "); try another RandomSeed");
    B := apply(flatten entries basis(T / J), b -> lift(b, T));
    gv := T_(a - 1);
    Bset := set B;
    R := sort toList(set apply(B, b -> gv * b) - Bset);
    mons := flatten entries basis(0, 5, T);
    E0 := select(mons, m -> not Bset#?m and not member(m, R));
    rows := flatten apply(#F, i -> apply(flatten entries basis(0, 5 - first degree G#i, T), mu -> (i, mu)));
    cols := E0 | R | B;
    A := templateMatrix(F, rows, cols);         -- over ZZ/p (problems.m2)
    nE := #E0; nR := #R;
    eCols := toList(0 ..< nE); erCols := toList(0 ..< nE + nR);
    reduces := ks -> (As := A^ks; rank As_erCols == rank As_eCols + nR);
    if not reduces toList(0 ..< #rows) then error(fn | ": the full expansion does not reduce R to B");
    -- greedy removal, last rows first (the highest multipliers)
    keep := toList(0 ..< #rows);
    for k in reverse toList(0 ..< #rows) do (trial := delete(k, keep); if reduces trial then keep = trial);
    Ak := A^keep;
    used := select(eCols, j -> Ak_{j} != 0);
    E := apply(used, j -> E0#j);
    Ak = Ak_(used | toList(nE ..< nE + nR + #B));
    rankE := rank Ak_(toList(0 ..< #E));
    expo := m -> first exponents m;
    new HashTable from {
        "generators" => GQ, "degrees" => apply(G, f -> first degree f),
        "data" => C, "nullspace" => Nm, "polynomials" => F,
        "basis" => B, "action" => a, "R" => R, "E" => E,
        "rows" => apply(keep, k -> rows#k), "fullRows" => #rows, "monomials" => #mons,
        "template" => Ak, "rankE" => rankE,
        "shape" => (#keep, #E + nR + #B)}))
