-- constraints.m2: Section 4.  m world points X_1..X_m linked by polynomial constraints,
-- imaged by n cameras into (P^2)^(mn) (Proposition 12, Corollary 13), and unlabeled points
-- (Example 14).

-- kk[w_(p,i,j)] for points p = 1..m, cameras i = 1..n, j = 0..2, Z^(mn)-graded: the block of
-- point p in camera i has degree e_((p-1)n + i).  For m = 2 this is rigidRing with w_1 = u, w_2 = v.
pointsRing = method(Options => {CoefficientRing => QQ})
pointsRing(ZZ, ZZ) := PolynomialRing => o -> (m, n) -> (
    if m < 1 or n < 1 then error("pointsRing: expected m, n >= 1, got " | toString(m, n));
    key := ("points", m, n, o.CoefficientRing);
    if not ringCache#?key then (
        w := getSymbol "w";
        ringCache#key = o.CoefficientRing(monoid[
            flatten flatten apply(m, p -> apply(n, i -> apply(3, j -> w_(p + 1, i + 1, j)))),
            Degrees => flatten apply(m * n, b -> toList(3 : unitDegree(m * n, b)))]));
    ringCache#key)

-- the ring of the constraints on m world points: X_(p,0..3)
worldRing = memoize((m, kk) -> (x := local X; kk(monoid[flatten apply(m, p -> apply(4, k -> x_(p + 1, k)))])))

-- the image of V(constraints) in (P^2)^(mn) under the multiview map of each point: eliminate
-- the world points (affine charts X_(p,3) = 1) from the graph, as for rigidMultiviewIdeal.
-- Strategy "Sparse" (default) eliminates for the sparse normal form A'_i = M_i A_i N of
-- rigidMultiviewIdeal with the constraints q(N X'_1, ..., N X'_m), which gives the ideal in the
-- coordinates w'_(p,i) = M_i w_(p,i); ImageCoordinates => "Original" maps it back.  For four
-- coplanar points and two cameras (Proposition 12) this is what finishes: the elimination with
-- the cameras as given ("Eliminate") is far slower.
multiPointIdeal = method(Options => {CoefficientRing => null, Strategy => "Sparse", ImageCoordinates => "Original"})
multiPointIdeal(List, List) := Ideal => o -> (A, constraints) -> (
    fn := "multiPointIdeal";
    A = checkGeneralPosition(fn, A);
    if not member(o.Strategy, {"Sparse", "Eliminate"}) then
        error(fn | ": unknown Strategy " | toString o.Strategy | "; expected \"Sparse\" or \"Eliminate\"");
    if not member(o.ImageCoordinates, {"Original", "Normalized"}) then
        error(fn | ": unknown ImageCoordinates " | toString o.ImageCoordinates | "; expected \"Original\" or \"Normalized\"");
    kk := if o.CoefficientRing === null then ring first A else o.CoefficientRing;
    A = apply(A, a -> cameraOver(fn, a, kk));
    if #constraints == 0 then error(fn | ": expected at least one constraint");
    W := ring first constraints;
    if any(constraints, q -> ring q =!= W) then error(fn | ": the constraints must lie in one ring");
    if numgens W % 4 != 0 then
        error(fn | ": expected the constraints in a ring with 4m variables (X_1, ..., X_m), got " | toString numgens W);
    m := numgens W // 4; n := #A;
    for q in constraints do for p to m - 1 do
        if #unique apply(exponents q, e -> sum take(e, {4 * p, 4 * p + 3})) != 1 then
            error(fn | ": the constraint " | toString q | " is not homogeneous in the point X_" | toString(p + 1));
    Wk := if coefficientRing W === kk then W else kk(monoid W);
    (N, M, Ap) := if o.Strategy == "Sparse" then sparseNormalForm A else (id_(kk^4), apply(n, i -> id_(kk^3)), A);
    R := pointsRing(m, n, CoefficientRing => kk);
    x := local x;
    S := kk(monoid[x_1 .. x_(3 * m), gens R, MonomialOrder => Eliminate(3 * m)]);
    toS := map(S, R, drop(gens S, 3 * m));
    X := apply(m, p -> matrix{{S_(3 * p)}, {S_(3 * p + 1)}, {S_(3 * p + 2)}, {1_S}});
    I := sum(m, p -> graphMinors(Ap, X#p, toS transpose matrix apply(n, i -> apply(3, j -> R_(3 * (p * n + i) + j)))));
    toW := map(S, Wk, flatten apply(m, p -> flatten entries(sub(N, S) * X#p)));
    I = I + ideal apply(constraints, q -> toW (if W === Wk then q else sub(q, Wk)));
    Jp := trim ideal (map(R, S, toList(3 * m : 0_R) | gens R)) selectInSubring(1, gens gb I);
    if o.ImageCoordinates == "Normalized" then Jp
    else ideal changeImageCoordinates(gens Jp, flatten toList(m : M)))

-- (10): det(cramer B_i, cramer C_j, cramer D_k, cramer E_l), one triangulation matrix per point,
-- all from the camera pair (1,2), for i, j, k, l in rows.  ImageCoordinates => "Normalized":
-- the same polynomials in the coordinates w'_(p,i) = M_i w_(p,i) of multiPointIdeal's sparse
-- normal form (F(w) becomes F(M^-1 w')), to compare with multiPointIdeal(..., ImageCoordinates
-- => "Normalized").
coplanarDeterminants = method(Options => {Rows => {1,2}, ImageCoordinates => "Original"})
coplanarDeterminants List := List => o -> A -> (
    A = checkGeneralPosition("coplanarDeterminants", A);
    if not member(o.ImageCoordinates, {"Original", "Normalized"}) then
        error("coplanarDeterminants: unknown ImageCoordinates " | toString o.ImageCoordinates | "; expected \"Original\" or \"Normalized\"");
    R := pointsRing(4, #A, CoefficientRing => ring first A);
    n := #A;
    Ws := apply(4, p -> fold((a, b) -> a | b, apply(n, i -> transpose matrix{apply(3, j -> R_(3 * (p * n + i) + j))})));
    Bs := apply(4, p -> triangulationMatrix(A, 1, 2, Ws#p));
    D := flatten flatten flatten for i in o.Rows list for j in o.Rows list for k in o.Rows list for l in o.Rows list
        det(cramerPoint(Bs#0, i) | cramerPoint(Bs#1, j) | cramerPoint(Bs#2, k) | cramerPoint(Bs#3, l));
    if o.ImageCoordinates == "Original" then return D;
    Minv := apply((sparseNormalForm A)#1, inverse);
    flatten entries changeImageCoordinates(matrix{D}, flatten toList(4 : Minv)))

-- Corollary 13: Q_ij for three points with squared distances d2 = {d12^2, d13^2, d23^2}
triangleConstraints = method(Options => {CoefficientRing => QQ})
triangleConstraints List := List => o -> d2 -> (
    if #d2 != 3 then error("triangleConstraints: expected three squared distances {d12^2, d13^2, d23^2}, got " | toString d2);
    W := worldRing(3, o.CoefficientRing);
    X := p -> apply(4, k -> W_(4 * (p - 1) + k));
    Q := (p, q, d) -> sum(3, k -> ((X p)#k * (X q)#3 - (X q)#k * (X p)#3)^2) - d * (X p)#3^2 * (X q)#3^2;
    {Q(1, 2, d2#0), Q(1, 3, d2#1), Q(2, 3, d2#2)})

-- Example 14: the quotient map (P^2)^2 -> Sym_2(P^2) in P^5, per camera; the image of an ideal
-- in rigidRing 2 (u = first point, v = second point) in kk[a_00..a_22, b_00..b_22]
unlabeledImage = method()
unlabeledImage Ideal := Ideal => J -> (
    R := ring J;
    if not ringKind#?R or ringKind#R =!= ("rigid", 2) then
        error("unlabeledImage: expected an ideal in rigidRing 2 (two cameras, two points), got one in " | toString R);
    kk := coefficientRing R;
    a := getSymbol "a"; b := getSymbol "b";
    pairs := {(0,0), (1,1), (2,2), (0,1), (0,2), (1,2)};
    -- degrees: u_i, v_i of camera 1 weigh (1,0), of camera 2 (0,1); a = u_1 v_1 weighs (2,0)
    T := kk(monoid[gens R, apply(pairs, p -> a_p) | apply(pairs, p -> b_p),
            Degrees => splice {3:{1,0}, 3:{0,1}, 3:{1,0}, 3:{0,1}, 6:{2,0}, 6:{0,2}}, MonomialOrder => Eliminate 12]);
    u := (i, j) -> T_(3 * (i - 1) + j); v := (i, j) -> T_(6 + 3 * (i - 1) + j);
    sym := (i, p) -> if p#0 == p#1 then 2 * u(i, p#0) * v(i, p#0) else u(i, p#1) * v(i, p#0) + u(i, p#0) * v(i, p#1);
    K := (map(T, R, take(gens T, 12))) J + ideal(apply(6, k -> T_(12 + k) - sym(1, pairs#k)) | apply(6, k -> T_(18 + k) - sym(2, pairs#k)));
    S := kk(monoid[apply(pairs, p -> a_p) | apply(pairs, p -> b_p), Degrees => splice {6:{1,0}, 6:{0,1}}]);
    trim ideal (map(S, T, toList(12 : 0_S) | gens S)) selectInSubring(1, gens gb K))

-- Corollary 13: the dimension of the closure of psi_A(V) for V = V(constraints) in (P^3)^m.
-- Eliminating the graph is out of reach for three points; instead, per
-- irreducible component P of V (affine charts X_(p,3) = 1, decompose), a random rational point
-- x of P (a zero of P plus dim P random affine linear forms with a linear prime) at which P is
-- smooth (rank of P's Jacobian = codim P), and the rank r of the differential of psi_A on the
-- tangent space T_x P.  Then r <= dim of the image of P <= dim P: the rank at a smooth point
-- bounds the generic rank from below, and the generic rank is at most the image dimension.
-- So r = dim P certifies dim = r (over the algebraic closure of ZZ/p).  Needs ZZ/p (rational
-- points by slicing).
imageDimension = method(Options => {MaxAttempts => 30})
imageDimension(List, List) := HashTable => o -> (A, constraints) -> (
    fn := "imageDimension";
    A = checkGeneralPosition(fn, A);
    kk := ring first A;
    if not isFinitePrimeField kk then error(fn | ": expected cameras over a finite field ZZ/p, got " | toString kk);
    if #constraints == 0 then error(fn | ": expected at least one constraint");
    W := ring first constraints;
    if numgens W % 4 != 0 then
        error(fn | ": expected the constraints in a ring with 4m variables (X_1, ..., X_m), got " | toString numgens W);
    m := numgens W // 4; n := #A;
    x := local x;
    Wa := kk(monoid[x_1 .. x_(3 * m)]);
    if any(constraints, q -> ring q =!= W) then error(fn | ": the constraints must lie in one ring");
    Wk := if coefficientRing W === kk then W else kk(monoid W);
    chart := map(Wa, Wk, flatten apply(m, p -> {Wa_(3 * p), Wa_(3 * p + 1), Wa_(3 * p + 2), 1_Wa}));
    I := ideal apply(constraints, q -> chart (if W === Wk then q else sub(q, Wk)));
    comps := decompose I;
    apply(comps, P -> (
        d := dim P;
        rk := null; attempt := 0;
        while rk === null and attempt < o.MaxAttempts do (
            attempt = attempt + 1;
            L := ideal apply(d, k -> random(1, Wa) + random kk);
            Z := P + L;
            if dim Z != 0 then continue;
            pts := select(decompose Z, M -> degree M == 1);
            if #pts == 0 then continue;
            pt := apply(gens Wa, y -> sub(y % first pts, kk));
            at := map(kk, Wa, pt);
            JP := at jacobian gens P;           -- (3m) x #gens
            if rank JP != 3 * m - d then continue;
            T := gens ker transpose JP;         -- tangent space, (3m) x d
            blocks := flatten apply(m, p -> apply(n, i -> (p, i)));
            -- the differential of x_p -> A_i (x_p, 1), modulo the image point itself
            D := matrix apply(blocks, b -> (
                    Ai := sub(A#(b#1), kk);
                    M := map(kk^3, kk^(3 * m), (r, c) -> if c // 3 == b#0 then Ai_(r, c % 3) else 0);
                    {M * T}));
            imgs := apply(blocks, b -> sub(A#(b#1), kk) * transpose matrix{append(take(pt, {3 * b#0, 3 * b#0 + 2}), 1_kk)});
            if any(imgs, v -> v == 0) then continue;
            E := fold((a, b) -> a ++ b, imgs);
            rk = rank(D | E) - #blocks);
        new HashTable from {"componentDim" => d, "rank" => rk, "certified" => rk === d}))
    )
