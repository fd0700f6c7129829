-- configurations.m2: distortion vectors u in N^(n+1) (Section 2.2) and
-- distortion configurations u = (u_0,...,u_n), u_i a finite subset of N^r (Section 4).
--
-- Internally every input is normalised to a "system": a HashTable with
--   "vector" => the one-parameter vector u (a List of ZZ), or null,
--   "config" => the configuration: a List of n+1 Lists of exponent vectors (Lists of ZZ),
--   "r"      => the number r of distortion parameters.
-- A vector u becomes the configuration u_i = {{0},{1},...,{u_i}} (the initial segments
-- of (10)).  Every error names the calling function and the offending argument.

isNonnegativeInteger = x -> instance(x, ZZ) and x >= 0

checkVector = (fn, u) -> (
    if #u == 0 then error(fn | ": expected a nonempty distortion vector u, got {}");
    for x in u do if not instance(x, ZZ) then
        error(fn | ": expected the distortion vector u to have nonnegative integer entries, but "
            | toString x | " (of class " | toString class x | ") is not an integer");
    for x in u do if x < 0 then
        error(fn | ": expected the distortion vector u to have nonnegative integer entries, but it has the negative entry "
            | toString x);
    if all(u, x -> x == 0) then
        error(fn | ": expected a nonzero distortion vector u (the paper fixes u != 0), got " | toString u);
    u)

checkConfiguration = (fn, U) -> (
    if #U == 0 then error(fn | ": expected a nonempty configuration, got {}");
    r := null;
    for i to #U - 1 do (
        ui := U#i;
        if not instance(ui, List) then
            error(fn | ": expected u_" | toString i | " to be a list of exponent vectors, got " | toString ui);
        if #ui == 0 then
            error(fn | ": the exponent set u_" | toString i | " is empty; each coordinate needs at least one exponent vector");
        for e in ui do (
            if not instance(e, List) then
                error(fn | ": expected the elements of u_" | toString i | " to be exponent vectors (lists of nonnegative integers), got " | toString e);
            if #e == 0 then
                error(fn | ": the exponent vector " | toString e | " in u_" | toString i | " has length 0; expected vectors in N^r with r >= 1");
            if not all(e, isNonnegativeInteger) then
                error(fn | ": expected nonnegative integer exponents, but u_" | toString i | " contains " | toString e);
            if r === null then r = #e
            else if #e != r then
                error(fn | ": exponent vectors of mixed length: the configuration starts with vectors in N^" | toString r
                    | " but u_" | toString i | " contains " | toString e | " of length " | toString(#e));
            );
        if #unique ui != #ui then
            error(fn | ": the exponent set u_" | toString i | " = " | toString ui | " repeats an exponent vector");
        );
    U)

-- toSystem: accept a one-parameter vector or a configuration
toSystem = (fn, u) -> (
    if not instance(u, List) then
        error(fn | ": expected a distortion vector (list of nonnegative integers) or a configuration (list of lists of exponent vectors), got "
            | toString u);
    if #u == 0 then error(fn | ": expected a nonempty distortion vector or configuration, got {}");
    if all(u, x -> instance(x, List)) then (
        U := checkConfiguration(fn, u);
        r := #(U#0#0);
        -- a configuration of initial segments {0},{1},...,{m} in N^1 is a distortion vector
        vec := if r == 1 and all(U, ui -> ui == apply(#ui, j -> {j})) then apply(U, ui -> #ui - 1) else null;
        if vec =!= null and all(vec, x -> x == 0) then vec = null;
        new HashTable from {"vector" => vec, "config" => U, "r" => r})
    else if any(u, x -> instance(x, List)) then
        error(fn | ": the distortion data " | toString u | " mixes integers and lists; expected a vector in N^(n+1) or a configuration of exponent sets")
    else (
        v := checkVector(fn, u);
        new HashTable from {"vector" => v, "config" => apply(v, m -> apply(m + 1, j -> {j})), "r" => 1})
    )

-- the ambient dimension N of X_[u]: N = |u| + n = (number of exponent vectors) - 1
ambientDimension = sys -> sum(sys#"config", ui -> #ui) - 1

checkRing = (fn, R, sys) -> (
    if not isPolynomialRing R then
        error(fn | ": expected an ideal in a polynomial ring, got an ideal in " | toString R);
    if not isField coefficientRing R then
        error(fn | ": expected a polynomial ring over a field, got coefficient ring " | toString coefficientRing R);
    if numgens R != #(sys#"config") then
        error(fn | ": the distortion data has length " | toString(#(sys#"config")) | " but the ring " | toString R
            | " has " | toString numgens R | " variables; expected one entry per coordinate x_0..x_n");
    if degreeLength R != 1 or any(degrees R, d -> d != {1}) then
        error(fn | ": expected a standard graded ring (all variables of degree 1), got degrees " | toString degrees R);
    R)

checkHomogeneous = (fn, I) -> (
    if not isHomogeneous I then
        error(fn | ": expected a homogeneous ideal (a projective variety X), but " | toString I | " is not homogeneous");
    if I == 1 then error(fn | ": the ideal is the unit ideal; X is empty");
    I)

checkStrategy = (fn, s, allowed) -> (
    if not member(s, allowed) then
        error(fn | ": unknown Strategy " | toString s | "; expected one of " | demark(", ", apply(allowed, a -> format toString a)));
    s)
