% Step encoding of a grounded STRIPS task for clingo's multi-shot solving: the rules of
% llmmap.execute.executor, one step at a time.  The facts come from llmmap.plan.optimal:
%   class(K)  uses(K,H)  pre(K,F)  add(K,F)  del(K,F)  init(F)  goal(F)
%   clears(K,G)  alt(K,S)           a class of actions that differ only in facts of groups
%                                   they need; S: what each needs besides pre, as opt(S,J)
%                                   conj(J) cpre(J,F); the one that applies empties each G
%   mem(K,A)  mpre(A,F)             the members that clash on their own (xdelm, xusem)
%   xdel(K,C) xdelm(A,C)  xuse(K,C) xusem(A,C)   a class, or one action of one, deletes a
%                                      fact that another needs or adds (clash group C)
%   in(G,F)   F is in group G: at most one fact of it holds;  eo(G)  exactly one
%   mutex(F,G)    F and G never hold together (redundant)
%   cost(K,W)     the class costs W (only when the problem minimises total cost)
% Facts are fluents only: static preconditions hold throughout and are left out.

#program base.
holds(F,0) :- init(F).
hand(H) :- uses(_,H).
#show occ/2.

#program step(t).
% Only classes whose preconditions may hold are grounded, so early steps stay small.
{ occ(K,t) } :- class(K), holds(F,t-1) : pre(K,F).
% A class of several actions is one of them, so what one of them needs must hold.  Classes
% share these conjunctions (e.g. "the object is at point p"), which keeps the rules few.
okconj(J,t) :- conj(J), holds(F,t-1) : cpre(J,F).
okalt(S,t) :- opt(S,J), okconj(J,t).
:- occ(K,t), alt(K,S), not okalt(S,t).
sel(A,t) :- occ(K,t), mem(K,A), holds(F,t-1) : mpre(A,F).

% Effects: delete then add; an added fact stays, an untouched fact persists.
gone(F,t) :- occ(K,t), del(K,F).
cleared(G,t) :- occ(K,t), clears(K,G).
gone(F,t) :- cleared(G,t), in(G,F).
holds(F,t) :- occ(K,t), add(K,F).
holds(F,t) :- holds(F,t-1), not gone(F,t).

% A hand does at most one action per step; a joint skill uses both hands.
:- hand(H), 2 { occ(K,t) : uses(K,H) }.

% No action deletes what another of the step needs or adds.  Only pairs that may meet are
% listed: actions that share a hand never do, nor do actions with mutex preconditions.
clash(C,t) :- occ(K,t), xuse(K,C).
clash(C,t) :- sel(A,t), xusem(A,C).
:- occ(K,t), xdel(K,C), clash(C,t).
:- sel(A,t), xdelm(A,C), clash(C,t).

% Invariants, true in every reachable state: they only prune the search.  Binary clauses
% propagate better than one at-most-one aggregate per group.
:- mutex(F,G), holds(F,t), holds(G,t).
:- eo(G), { holds(F,t) : in(G,F) } 0.

% Steps past the horizon asked for stay empty.
#external idle(t).
:- idle(t), occ(_,t).

#program sequential(t).
:- 2 { occ(K,t) : class(K) }.

#program check(t).
#external query(t).
:- query(t), goal(F), not holds(F,t).

#program fewest(h).
% Least total cost first (priority 1) when there are costs, then the fewest actions.
#minimize { W@1,K,T : occ(K,T), cost(K,W), T <= h }.
#minimize { 1@0,K,T : occ(K,T), T <= h }.
