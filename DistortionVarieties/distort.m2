-- distort.m2: Lemma 3.7 (the i-th distortion of a monomial) and p_[i] (before Example 3.9).
--
-- Lemma 3.7: for x^nu and 0 <= i <= nu.u there is a unique standard monomial m (standard
-- for the Groebner basis of Lemma 3.6) with m |-> x^nu lambda^i.  Which monomials are
-- standard depends on the term order of the scroll ideal:
--
-- "Diagonal" (Lemma 3.6, initial ideal (19)): the leading term of a 2x2 minor is its main
-- diagonal top_k * bottom_l (k < l).  With blocks of x_p = (x_p_0..x_p_up) this forbids
--   x_p_s x_p_t  (t >= s+2)   and   x_p_s x_q_t  (p < q, s < u_p, t >= 1).
-- So inside a block the exponent sits on two consecutive variables, and a later block
-- carries weight only if all earlier blocks are saturated: the weight i is poured into the
-- blocks in their order, greedily.  This order is the lexicographic order
-- x_0_0 > x_0_1 > ... > x_n_un.
--
-- "AntiDiagonal": the leading term is top_l * bottom_k (the order of M2's default GRevLex
-- ring in the natural variable order).  This forbids
--   x_p_s x_p_t  (1 <= s <= t < u_p)   and   x_p_s x_q_t  (p < q, s >= 1, t < u_q),
-- so a block uses x_p_0, x_p_up and at most one interior variable to the first power, and
-- weight is poured greedily from the last block backwards.  This initial ideal is not
-- squarefree (it contains x_p_1^2 when u_p >= 2), but standard monomials are still unique:
-- each graded piece (nu, i) of the toric coordinate ring of S_u has dimension one.
--
-- Both descriptions are checked against the normal form modulo the scroll ideal in the
-- corresponding monomial order in the tests.  Theorem 3.10 holds for either one: its proof
-- only uses that standard monomials are unique (Lemma 3.7).  The paper's Example 3.9 uses
-- the diagonal order; the list in its Example 3.8 is the anti-diagonal one (see docs).

scrollOrders = {"Diagonal", "AntiDiagonal"}

-- the i-th distortion of x^nu as a sparse exponent list {(j, e), ...} over the coordinates
-- of P^N (block k occupies positions offset_k .. offset_k + u_k), or null if i > nu.u.
-- Sparse, because a ring element is then a product of at most deg(x^nu) powers.
distortSparse = (nu, i, u, offsets, ord) -> (
    n1 := #u;
    if i < 0 or i > sum(n1, k -> nu#k * u#k) then return null;
    w := new MutableList from (n1 : 0);
    rest := i;
    for k in (if ord == "Diagonal" then toList(0 .. n1 - 1) else reverse toList(0 .. n1 - 1)) do (
        m := min(rest, nu#k * u#k); w#k = m; rest = rest - m);
    flatten for k to n1 - 1 list (
        a := nu#k; uk := u#k; wk := w#k; o := offsets#k;
        if a == 0 then {}
        else if ord == "Diagonal" then (
            s := wk // a; r := wk % a;
            if r > 0 then {(o + s, a - r), (o + s + 1, r)} else {(o + s, a)})
        else if uk == 0 then {(o, a)}
        else (
            b := wk // uk; rr := wk % uk;
            if rr == 0 then select({(o, a - b), (o + uk, b)}, p -> p#1 > 0)
            else select({(o, a - b - 1), (o + rr, 1), (o + uk, b)}, p -> p#1 > 0))))

blockOffsets = u -> prepend(0, accumulate(plus, 0, apply(u, x -> x + 1)))

-- the same as a dense exponent vector (of length |u| + n + 1)
distortExponent = (nu, i, u, ord) -> (
    sp := distortSparse(nu, i, u, blockOffsets u, ord);
    if sp === null then return null;
    e := new MutableList from (sum u + #u : 0);
    scan(sp, p -> e#(p#0) = e#(p#0) + p#1);
    toList e)

-- the largest i for which p_[i] exists: the smallest u-weight of a monomial of p
maxDistortion = (p, u) -> min apply(exponents p, nu -> sum(#u, k -> nu#k * u#k))

distortInto = (fn, p, i, S, ord) -> (
    D := distortionRingData S;
    u := D#"system"#"vector";
    if p == 0 then return 0_S;
    kk := coefficientRing S;
    offsets := blockOffsets u;
    sum(listForm p, (nu, c) -> (
        e := distortSparse(nu, i, u, offsets, ord);
        if e === null then
            error(fn | ": the distortion p_[" | toString i | "] does not exist: i must lie between 0 and the smallest u-weight "
                | toString maxDistortion(p, u) | " of the monomials of p (Lemma 3.7)");
        promote(c, kk) * product(e, q -> S_(q#0)^(q#1)))))

distort = method(Options => {ScrollOrder => "Diagonal", Variable => null})
distort(RingElement, ZZ, List) := RingElement => o -> (p, i, u) -> (
    fn := "distort";
    R := ring p;
    sys := toSystem(fn, u);
    if sys#"vector" === null then
        error(fn | ": expected a one-parameter distortion vector u in N^(n+1), got " | toString u);
    checkRing(fn, R, sys);
    if not isHomogeneous p then error(fn | ": expected a homogeneous polynomial, got " | toString p);
    if not member(o.ScrollOrder, scrollOrders) then
        error(fn | ": unknown ScrollOrder " | toString o.ScrollOrder | "; expected \"Diagonal\" or \"AntiDiagonal\"");
    S := distortionRing(R, u, Variable => o.Variable);
    distortInto(fn, p, i, S, o.ScrollOrder))
distort(RingElement, List) := List => o -> (p, u) -> (
    sys := toSystem("distort", u);
    if sys#"vector" === null then
        error("distort: expected a one-parameter distortion vector u in N^(n+1), got " | toString u);
    checkRing("distort", ring p, sys);
    if p == 0 then return {};
    apply(maxDistortion(p, u) + 1, i -> distort(p, i, u, o)))
