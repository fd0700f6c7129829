-- multiview.m2: the rings of (P^2)^n and (P^2)^n x (P^2)^n, the multiview ideal I_A,
-- the triangulation matrices B^{jk} of (1) and the Cramer points of (2).

ringCache = new MutableHashTable
ringKind = new MutableHashTable   -- ring => ("rigid" | "multiview", n)

unitDegree = (m, i) -> apply(m, k -> if k == i then 1 else 0)

-- kk[u_(i,j)], Z^n-graded: u_(i,0..2) has degree e_i
multiviewRing = method(Options => {CoefficientRing => QQ, Variable => "u"})
multiviewRing ZZ := PolynomialRing => o -> n -> (
    if n < 1 then error("multiviewRing: expected n >= 1, got " | toString n);
    key := ("multiview", n, o.CoefficientRing, toString o.Variable);
    if not ringCache#?key then (
        u := getSymbol toString o.Variable;
        ringCache#key = o.CoefficientRing(monoid[flatten apply(n, i -> apply(3, j -> u_(i + 1, j))),
            Degrees => flatten apply(n, i -> toList(3 : unitDegree(n, i)))]);
        ringKind#(ringCache#key) = ("multiview", n));
    ringCache#key)

-- kk[u_(i,j), v_(i,j)], Z^(2n)-graded in the order (u_1,...,u_n,v_1,...,v_n) of the paper
rigidRing = method(Options => {CoefficientRing => QQ})
rigidRing ZZ := PolynomialRing => o -> n -> (
    if n < 1 then error("rigidRing: expected n >= 1, got " | toString n);
    key := ("rigid", n, o.CoefficientRing);
    if not ringCache#?key then (
        u := getSymbol "u"; v := getSymbol "v";
        ringCache#key = o.CoefficientRing(monoid[
            flatten apply(n, i -> apply(3, j -> u_(i + 1, j))) | flatten apply(n, i -> apply(3, j -> v_(i + 1, j))),
            Degrees => flatten apply(2 * n, i -> toList(3 : unitDegree(2 * n, i)))]);
        ringKind#(ringCache#key) = ("rigid", n));
    ringCache#key)

-- the 3 x n matrices whose i-th columns are the image points u_i and v_i
pointMatrices = method()
pointMatrices Ring := Sequence => S -> (
    if not ringKind#?S then error("pointMatrices: expected a ring made by rigidRing or multiviewRing, got " | toString S);
    (kind, n) := ringKind#S;
    cols := apply(numgens S // 3, i -> transpose matrix{apply(3, j -> S_(3 * i + j))});
    if kind == "rigid" then (fold((a, b) -> a | b, take(cols, n)), fold((a, b) -> a | b, drop(cols, n)))
    else fold((a, b) -> a | b, cols))

-- B^{jk} of (1): [A_j u_j 0 ; A_k 0 u_k], u_i the i-th column of W
triangulationMatrix = method()
triangulationMatrix(List, ZZ, ZZ, Matrix) := Matrix => (A, j, k, W) -> (
    n := #A;
    if j < 1 or k < 1 or j > n or k > n or j == k then
        error("triangulationMatrix: expected two distinct camera indices between 1 and " | toString n | ", got " | toString(j, k));
    if numrows W != 3 or numcols W != n then
        error("triangulationMatrix: expected a 3x" | toString n | " matrix of image points, got " | toString numrows W | "x" | toString numcols W);
    S := ring W;
    Aj := sub(A#(j - 1), S); Ak := sub(A#(k - 1), S);
    z := map(S^3, S^1, 0);
    (Aj | W_{j - 1} | z) || (Ak | z | W_{k - 1}))

-- the first four of the signed maximal minors of B with row i deleted: X = that vector, (2)
cramerPoint = method()
cramerPoint(Matrix, ZZ) := Matrix => (B, i) -> (
    if numrows B != 6 or numcols B != 6 then
        error("cramerPoint: expected a 6x6 triangulation matrix, got " | toString numrows B | "x" | toString numcols B);
    if i < 1 or i > 6 then error("cramerPoint: expected a row index i between 1 and 6, got " | toString i);
    Bi := B^(toList delete(i - 1, toList(0 .. 5)));
    transpose matrix{apply(4, m -> (-1)^m * det Bi_(toList delete(m, toList(0 .. 5))))})

-- the graph of the multiview map (3) at the world point X (a 4x1 matrix over some ring): the 2x2
-- minors of [A_i X | w_i], w_i the i-th column of W
graphMinors = (A, X, W) -> sum(#A, i -> minors(2, sub(A#i, ring X) * X | W_{i}))

-- Q(X, Y) with X, Y replaced by 4x1 matrices of polynomials
substituteConstraint = (Q, Xv, Yv) -> (map(ring Xv, ring Q, flatten entries Xv | flatten entries Yv)) Q

-- I_A by eliminating the world point from the graph of (3) over the affine chart X_3 = 1
-- (the components over the focal points that the chart adds lie inside V_A)
multiviewIdeal = method(Options => {CoefficientRing => null, Variable => "u"})
multiviewIdeal List := Ideal => o -> A -> (
    A = checkGeneralPosition("multiviewIdeal", A);
    kk := if o.CoefficientRing === null then ring first A else o.CoefficientRing;
    A = apply(A, a -> cameraOver("multiviewIdeal", a, kk));
    S := multiviewRing(#A, CoefficientRing => kk, Variable => o.Variable);
    W := pointMatrices S;
    x := local x;
    T := kk(monoid[x_0 .. x_2, gens S, MonomialOrder => Eliminate 3]);
    X := matrix{{T_0}, {T_1}, {T_2}, {1_T}};
    WT := (map(T, S, drop(gens T, 3))) W;
    I := graphMinors(A, X, WT);
    back := map(S, T, toList(3 : 0_S) | gens S);
    trim ideal back selectInSubring(1, gens gb I))

-- a camera over QQ reduced mod p: clear denominators first (a camera is defined up to scale)
cameraOver = (fn, a, kk) -> (
    if ring a === kk then a
    else if ring a === QQ and char kk > 0 then (
        d := lcm apply(flatten entries a, c -> denominator c);
        b := sub(lift(d * a, ZZ), kk);
        if rank b != 3 then
            error(fn | ": a camera has rank " | toString rank b | " modulo " | toString char kk | "; choose another prime");
        b)
    else error(fn | ": cannot move cameras over " | toString ring a | " to " | toString kk
        | "; expected cameras over QQ or over the CoefficientRing itself"))
