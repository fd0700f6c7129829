-- fan.m2: Remark 5, the multidegrees of a universal Groebner basis.  gfan enumerates every
-- reduced Groebner basis (the maximal cones of the Groebner fan); their union is the universal
-- Groebner basis.  With Symmetry (coordinate permutations that fix the ideal) gfan lists one
-- basis per orbit.
--
-- Why not gfanInterface's gfan: it parses every polynomial of every basis into Macaulay2, and
-- for J_A with two cameras gfan prints thousands of bases, hundreds of megabytes of text.  A reduced Groebner basis of a multihomogeneous ideal consists of multihomogeneous
-- polynomials, so the multidegree of each element is that of its leading monomial: gfan's own
-- _leadingterms reduces the output to the leading monomials, and only those are read here.
-- The result is the set of multidegrees of the universal Groebner basis (closed under the
-- group, since gfan lists orbit representatives only).

gfanExecutable = null
gfanRun = (fn, args, input) -> (
    if gfanExecutable === null then gfanExecutable = findProgram("gfan", "gfan _version",
        RaiseError => false);
    if gfanExecutable === null then
        error(fn | ": gfan not found; install it with `make deps` (Debian package gfan)");
    inFile := temporaryFileName() | ".gfan";
    inFile << input << close;
    r := runProgram(gfanExecutable, args | " < " | inFile, RaiseError => false);
    removeFile inFile;
    if r#"return value" != 0 then error(fn | ": gfan failed: " | r#"error");
    r#"output")

permutationGroup = gensP -> (
    m := #(first gensP);
    G := {toList(0 .. m - 1)}; fresh := G;
    while #fresh > 0 do (
        next := unique flatten apply(fresh, g -> apply(gensP, s -> apply(g, i -> s#i)));
        fresh = select(next, g -> not member(g, G));
        G = G | fresh);
    G)

groebnerFanDegrees = method(Options => {Symmetry => {}})
groebnerFanDegrees Ideal := HashTable => o -> I -> (
    fn := "groebnerFanDegrees";
    R := ring I;
    kk := coefficientRing R;
    if not (kk === QQ or isFinitePrimeField kk) then error(fn | ": expected coefficients in QQ or ZZ/p, got " | toString kk);
    if not isHomogeneous I then error(fn | ": expected a homogeneous ideal");
    m := numgens R;
    syms := o.Symmetry;
    if not instance(syms, List) then error(fn | ": expected Symmetry a list of permutations");
    for s in syms do (
        if not (instance(s, List) and sort s == toList(0 .. m - 1)) then
            error(fn | ": Symmetry: " | toString s | " is not a permutation of 0.." | toString(m - 1));
        if (map(R, R, apply(s, i -> R_i))) I != I then
            error(fn | ": Symmetry: the permutation " | toString s | " does not fix the ideal"));
    -- gfan input: names x001, x002, ... of equal length (gfan's parser confuses x1 with x10)
    w := #toString m;
    names := apply(m, i -> "x" | concatenate((w - #toString(i + 1)) : "0") | toString(i + 1));
    S := kk(monoid[apply(names, getSymbol)]);
    toS := map(S, R, gens S);
    ringString := (if char kk == 0 then "Q" else "Z/" | toString char kk | "Z") | "[" | demark(",", names) | "]";
    input := ringString | newline | "{" | demark(",\n", apply(flatten entries gens I, g -> toString toS g)) | "}" | newline;
    if #syms > 0 then input = input | "{" | demark(",", apply(syms, s -> "(" | demark(",", apply(s, toString)) | ")")) | "}" | newline;
    bases := gfanRun(fn, "_bases" | (if #syms > 0 then " --symmetry" else ""), input);
    lead := gfanRun(fn, "_leadingterms -m", bases);
    -- the list of lists of monomials after the ring line
    body := concatenate drop(lines lead, 1);
    lists := select(separate("\\}", body), t -> match("x", t));
    exps := t -> (
        e := new MutableList from (m : 0);
        for mm in select("x[0-9]+(\\^[0-9]+)?", t) do (
            parts := separate("\\^", mm);
            e#(value substring(1, parts#0) - 1) = e#(value substring(1, parts#0) - 1) + (if #parts > 1 then value parts#1 else 1));
        toList e);
    monomialsPerBasis := apply(lists, t -> select(separate(",", t), mm -> match("x", mm)));
    group := if #syms == 0 then {toList(0 .. m - 1)} else permutationGroup syms;
    -- the multidegrees of the leading monomials, closed under the group
    dg := e -> sum(m, i -> e#i * (degree R_i));
    D := sort unique flatten apply(unique flatten monomialsPerBasis, mm -> (
        e := exps mm;
        apply(group, s -> (f := new MutableList from (m : 0); scan(m, i -> f#(s#i) = e#i); dg toList f))));
    new HashTable from {"bases" => #monomialsPerBasis, "groupOrder" => #group,
        "leadingMonomials" => #flatten monomialsPerBasis, "degrees" => D})
