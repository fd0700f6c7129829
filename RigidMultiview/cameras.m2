-- cameras.m2: camera configurations A = (A_1,...,A_n), 3x4 matrices of rank 3, focal points,
-- general position (Section 1: distinct, no three on a line, no four on a plane), epipoles.

-- Results for a camera list (a List, which has no cache of its own) are kept in tables that
-- hold their last `bound` entries, first in first out, so that a long session does not grow
-- without limit; a result dropped is recomputed when asked for again.
boundedCache = bound -> new MutableHashTable from {"bound" => bound, "keys" => {}, "values" => new MutableHashTable}
cacheLookup = (C, key, f) -> (
    V := C#"values";
    if V#?key then return V#key;
    v := f();
    V#key = v;
    C#"keys" = append(C#"keys", key);
    if #C#"keys" > C#"bound" then (remove(V, first C#"keys"); C#"keys" = drop(C#"keys", 1));
    v)

checkCameras = (fn, A) -> (
    if not instance(A, List) then error(fn | ": expected a list of 3x4 camera matrices, got " | toString A);
    if #A < 2 then error(fn | ": expected at least n = 2 cameras, got " | toString(#A));
    for i to #A - 1 do (
        a := A#i;
        if not instance(a, Matrix) then
            error(fn | ": camera " | toString(i + 1) | " is not a matrix: " | toString a);
        if numrows a != 3 or numcols a != 4 then
            error(fn | ": camera " | toString(i + 1) | " is " | toString numrows a | "x" | toString numcols a
                | "; expected a 3x4 matrix");
        );
    -- integer matrices are cameras over QQ
    A = apply(A, a -> if ring a === ZZ then sub(a, QQ) else a);
    rings := unique apply(A, ring);
    if #rings > 1 then
        error(fn | ": the cameras are over different rings " | toString rings | "; expected one coefficient field");
    kk := first rings;
    if not (isField kk and (kk === QQ or isFinitePrimeField kk)) then
        error(fn | ": expected cameras over QQ (or ZZ) or a prime field ZZ/p, got " | toString kk);
    for i to #A - 1 do if rank A#i != 3 then
        error(fn | ": camera " | toString(i + 1) | " has rank " | toString rank A#i | "; expected rank 3");
    A)

-- the focal point f_i spans the kernel of A_i; normalised to a primitive integer vector over QQ
focalPoint = a -> (
    f := gens ker a;
    if ring a === QQ then (
        d := lcm apply(flatten entries f, c -> denominator c);
        f = d * f;
        g := gcd apply(flatten entries f, c -> numerator c);
        f = (1/g) * f);
    f)

focalPoints = method()
focalPoints List := List => A -> (
    A = checkCameras("focalPoints", A);
    apply(A, focalPoint))

-- the first violated condition of general position, or null
generalPositionFailure = F -> (
    n := #F;
    for c in subsets(n, 2) do if rank(F#(c#0) | F#(c#1)) < 2 then
        return "the focal points of cameras " | toString(c#0 + 1) | " and " | toString(c#1 + 1) | " coincide";
    for c in subsets(n, 3) do if rank fold((x, y) -> x | y, F_c) < 3 then
        return "the focal points of cameras " | demark(", ", apply(c, i -> toString(i + 1))) | " are collinear";
    for c in subsets(n, 4) do if rank fold((x, y) -> x | y, F_c) < 4 then
        return "the focal points of cameras " | demark(", ", apply(c, i -> toString(i + 1))) | " are coplanar";
    null)

isGeneralPosition = method()
isGeneralPosition List := Boolean => A -> (
    A = checkCameras("isGeneralPosition", A);
    generalPositionFailure focalPoints A === null)

checkGeneralPosition = (fn, A) -> (
    A = checkCameras(fn, A);
    reason := generalPositionFailure apply(A, focalPoint);
    if reason =!= null then error(fn | ": the cameras are not in general position: " | reason);
    A)

-- the epipole e_{j<-k} = A_j f_k, the image of the focal point of camera k in camera j
epipole = method()
epipole(List, ZZ, ZZ) := Matrix => (A, j, k) -> (
    A = checkCameras("epipole", A);
    if j < 1 or k < 1 or j > #A or k > #A or j == k then
        error("epipole: expected two distinct camera indices between 1 and " | toString(#A) | ", got " | toString(j, k));
    A#(j - 1) * focalPoint A#(k - 1))

randomCameras = method(Options => {CoefficientRing => QQ, Height => 20, RandomSeed => null, MaxAttempts => 100})
randomCameras ZZ := List => o -> n -> (
    if n < 2 then error("randomCameras: expected n >= 2 cameras, got " | toString n);
    kk := o.CoefficientRing;
    if not (instance(kk, Ring) and (kk === QQ or isFinitePrimeField kk)) then
        error("randomCameras: expected CoefficientRing QQ or ZZ/p, got " | toString kk);
    -- checked here: M2's random with Height 0 ends the session (a floating point exception)
    if not (instance(o.Height, ZZ) and o.Height > 0) then
        error("randomCameras: expected Height a positive integer, got " | toString o.Height);
    if not (instance(o.MaxAttempts, ZZ) and o.MaxAttempts > 0) then
        error("randomCameras: expected MaxAttempts a positive integer, got " | toString o.MaxAttempts);
    if not (o.RandomSeed === null or instance(o.RandomSeed, ZZ)) then
        error("randomCameras: expected RandomSeed an integer (or null), got " | toString o.RandomSeed);
    if o.RandomSeed =!= null then setRandomSeed o.RandomSeed;
    for t to o.MaxAttempts - 1 do (
        A := apply(n, i -> if kk === QQ then sub(random(ZZ^3, ZZ^4, Height => o.Height), QQ) else random(kk^3, kk^4));
        if all(A, a -> rank a == 3) and generalPositionFailure apply(A, focalPoint) === null then return A);
    error("randomCameras: no configuration in general position after " | toString o.MaxAttempts
        | " attempts; use a larger field or Height"))
