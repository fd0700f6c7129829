-- models.m2: the two-view models of Sections 1-2 and the distortion configurations of
-- Tables 1-3, derived from the epipolar constraints (6), (21), (22).
--
-- Models live in kk[x11..x33], x = (x_ij) the fundamental/essential matrix:
--   "F"   det(x)                                          (Example 1.1)
--   "E"   det(x) and the Demazure cubics 2xx^Tx - tr(xx^T)x   (Example 2.2)
--   "G"   closure of {x : kxk in E}, k = diag(f,f,1)       (Example 2.3, the paper's code)
--   "G'"  closure of {x : xk in E}                          (Example 2.4, "P = X*K")
--   "G''" the transpose of G'                               (Example 2.5)
--
-- In (6), u^T x v with v = (U_1, 1 + lambda|U_1|^2) on the right: a distortion of the
-- right camera (U_1) multiplies the last column x13,x23,x33, one of the left camera (U_2)
-- the last row.  In a descriptor "left + X + right" the right-hand side therefore acts on
-- columns and the left-hand side on rows; this is the reading of Table 1 and Example 2.5
-- (v = (0,0,1,0,0,1,0,0,1) is "X+lambda").  A focal length f on the right (columns) gives
-- G' = {x k in E}, on the left G'' = {k x in E}, on both G.

modelRings = new MutableHashTable
modelCache = new MutableHashTable

twoViewModelNames = {"F", "E", "G", "G'", "G''"}

twoViewDescriptors = {
    -- Table 1, u = (0,0,1,0,0,1,1,1,2)
    "lambda+F+lambda", "lambda+E+lambda", "lambdaf+E+flambda", "lambda+E+flambda",
    -- Table 1, v = (0,0,1,0,0,1,0,0,1)
    "F+lambda", "E+lambda", "f+E+flambda", "E+flambda", "f+E+lambda",
    -- Table 2, the two-parameter configuration of (21)
    "lambda1+F+lambda2", "lambda1+E+lambda2", "lambda1f+E+flambda2", "lambda1+E+flambda2",
    -- Table 3, the four-parameter configuration of (22)
    "lambda1mu1+F+lambda2mu2", "lambda1mu1+E+lambda2mu2", "lambda1mu1f+E+flambda2mu2", "lambda1mu1+E+flambda2mu2"}

modelRing = kk -> (
    if not modelRings#?kk then (
        xs := apply({11, 12, 13, 21, 22, 23, 31, 32, 33}, ij -> getSymbol("x" | toString ij));
        modelRings#kk = kk(monoid[xs]));
    modelRings#kk)

demazureIdeal = P -> minors(1, 2 * P * transpose(P) * P - trace(P * transpose P) * P) + ideal det P

-- the closure of {x : K1 x K2 in E} for K1, K2 in {1, diag(f,f,1)}: saturate by f, eliminate f
focalModel = (kk, left, right) -> (
    R := modelRing kk;
    f := local dvf;
    A := kk(monoid[{f} | apply(gens R, baseName)]);
    X := transpose genericMatrix(A, A_1, 3, 3);
    K := matrix{{A_0, 0, 0}, {0, A_0, 0}, {0, 0, 1}};
    P := (if left then K else id_(A^3)) * X * (if right then K else id_(A^3));
    G := eliminate({A_0}, saturate(demazureIdeal P, A_0));
    trim (map(R, A, {0_R} | gens R)) G)

transposeMap = R -> map(R, R, {R_0, R_3, R_6, R_1, R_4, R_7, R_2, R_5, R_8})

computeModel = (name, kk) -> (
    R := modelRing kk;
    X := transpose genericMatrix(R, 3, 3);
    if name == "F" then ideal det X
    else if name == "E" then trim demazureIdeal X
    else if name == "G" then focalModel(kk, true, true)
    else if name == "G'" then focalModel(kk, false, true)
    else trim (transposeMap R) twoViewModel("G'", CoefficientRing => kk))

-- descriptor parsing ------------------------------------------------------------------

normalizeDescriptor = s -> (
    t := replace(" ", "", s);
    t = replace("λ", "lambda", t);
    t = replace("μ", "mu", t);
    t = replace("₁", "1", t);
    replace("₂", "2", t))

-- a side such as "lambda1f" or "flambda2mu2": (has f, list of parameters (name, power))
parseSide = (fn, desc, side) -> (
    focal := false; params := {};
    rest := side;
    while #rest > 0 do (
        m := regex("^(f|lambda[0-9]*|mu[0-9]*)", rest);
        if m === null then
            error(fn | ": cannot read " | format rest | " in the descriptor " | format desc
                | "; expected the tokens f, lambda, lambda1, lambda2, mu1, mu2 (or λ, μ)");
        tok := substring(m#1, rest);
        rest = substring(m#1#1, rest);
        if tok == "f" then (
            if focal then error(fn | ": the focal length f appears twice on one side of " | format desc);
            focal = true)
        else (
            power := if match("^lambda", tok) then 1 else 2;
            if member(tok, apply(params, first)) then
                error(fn | ": the parameter " | tok | " appears twice on one side of " | format desc);
            params = append(params, (tok, power))));
    (focal, params))

parseDescriptor = (fn, desc) -> (
    if not instance(desc, String) then error(fn | ": expected a String, got " | toString desc);
    t := normalizeDescriptor desc;
    parts := separate("\\+", t);
    modelPositions := select(#parts, k -> member(parts#k, {"F", "E"}));
    if #parts < 1 or #parts > 3 or #modelPositions != 1 then
        error(fn | ": unknown model or descriptor " | format desc | "; expected one of "
            | demark(", ", twoViewModelNames) | " or a descriptor such as \"lambda+E+flambda\" (see twoViewDescriptors)");
    p := first modelPositions;
    base := parts#p;
    if p > 1 or #parts - p > 2 then error(fn | ": cannot read the descriptor " | format desc);
    (fl, left) := if p == 1 then parseSide(fn, desc, parts#0) else (false, {});
    (fr, right) := if p + 1 < #parts then parseSide(fn, desc, parts#(p + 1)) else (false, {});
    if base == "F" and (fl or fr) then
        error(fn | ": " | format desc | " puts a focal length f next to F; F is already uncalibrated, f combines with E only");
    model := if base == "F" then "F" else if fl and fr then "G" else if fr then "G'" else if fl then "G''" else "E";
    -- parameters: one coordinate per distinct name, ordered by the power of |U|^2 they
    -- multiply (lambda before mu), then right side (U_1, columns) before left side.
    names := unique(apply(right, first) | apply(left, first));
    keyOf := nm -> (
        pw := (select(right | left, q -> q#0 == nm))#0#1;
        (pw, if member(nm, apply(right, first)) then 0 else 1, nm));
    params := apply(sort apply(names, nm -> keyOf nm), q -> q#2);
    new HashTable from {"model" => model, "left" => apply(left, first), "right" => apply(right, first),
        "parameters" => params, "powers" => hashTable(left | right)})

-- the configuration: x_ij is multiplied by (row factor i of the left vector) times (column
-- factor j of the right vector); rows/columns 1,2 carry 1, row/column 3 carries
-- 1 + sum of its parameters times powers of |U|^2.  So u_ij = A_i + B_j (Minkowski sum).
configurationOf = P -> (
    params := P#"parameters"; r := #params;
    unitVec := nm -> apply(params, q -> if q == nm then 1 else 0);
    zero := toList(r : 0);
    third := side -> {zero} | apply(side, unitVec);
    A := {{zero}, {zero}, third P#"left"};
    B := {{zero}, {zero}, third P#"right"};
    orderKey := e -> {sum e} | apply(e, x -> -x);
    flatten apply(3, i -> apply(3, j -> (
        S := unique flatten apply(A#i, a -> apply(B#j, b -> a + b));
        apply(sort apply(S, e -> (orderKey e, e)), q -> q#1)))))

distortionConfiguration = method()
distortionConfiguration String := List => desc -> (
    P := parseDescriptor("distortionConfiguration", desc);
    if #(P#"parameters") == 0 then
        error("distortionConfiguration: the descriptor " | format desc | " has no distortion parameter");
    U := configurationOf P;
    if #(P#"parameters") == 1 then apply(U, ui -> #ui - 1) else U)

twoViewModel = method(Options => {CoefficientRing => QQ})
twoViewModel String := Ideal => o -> name -> (
    kk := o.CoefficientRing;
    if not isField kk then error("twoViewModel: expected CoefficientRing to be a field, got " | toString kk);
    nm := if member(name, twoViewModelNames) then name else (parseDescriptor("twoViewModel", name))#"model";
    key := (nm, kk);
    if not modelCache#?key then (
        I := computeModel(nm, kk);
        -- a model knows its parametrization: tropicalFan starts from it unless given another
        if kk === QQ then I.cache#Parametrization = twoViewParametrization nm;
        modelCache#key = I);
    modelCache#key)

-- rational parametrizations of the two-view models (x in row-major order x11, x12, ..., x33),
-- used for starting cones of their tropical varieties (tropical.m2):
--   F: x = U V with U 3x2, V 2x3 (rank at most 2);
--   E: x = [t]_x R(s), R(s) = (1 - s.s) I + 2 s s^T + 2 [s]_x (Cayley, a scalar multiple of a
--      rotation) and [t]_x the cross-product matrix of the translation t;
--   G: x = K e K, G': x = e K, G'': x = K e with K = diag(1, 1, f) (inverse of diag(f, f, 1) up to
--      scale) and e the parametrization of E.
parametrizationRings = new MutableHashTable
twoViewParametrization = method()
twoViewParametrization String := List => name -> (
    nm := if member(name, twoViewModelNames) then name else (parseDescriptor("twoViewParametrization", name))#"model";
    if not parametrizationRings#?nm then parametrizationRings#nm = (
        p := local p;
        if nm == "F" then (
            P := QQ(monoid[p_1 .. p_12]);
            U := matrix{{P_0, P_1}, {P_2, P_3}, {P_4, P_5}};
            V := matrix{{P_6, P_7, P_8}, {P_9, P_10, P_11}};
            flatten entries (U * V))
        else (
            nf := if nm == "E" then 0 else 1;
            P = QQ(monoid[p_1 .. p_(6 + nf)]);
            s := transpose matrix{{P_0, P_1, P_2}};
            t := {P_3, P_4, P_5};
            cross := v -> matrix{{0, -v#2, v#1}, {v#2, 0, -v#0}, {-v#1, v#0, 0}};
            Rot := (1 - (transpose s * s)_(0, 0)) * id_(P^3) + 2 * s * transpose s + 2 * cross flatten entries s;
            e := cross t * Rot;
            K := if nf == 1 then matrix{{1, 0, 0}, {0, 1, 0}, {0, 0, P_6}};
            x := if nm == "E" then e else if nm == "G" then K * e * K else if nm == "G'" then e * K else K * e;
            flatten entries x));
    parametrizationRings#nm)
