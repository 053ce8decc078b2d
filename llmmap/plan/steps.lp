% Step encoding of a grounded STRIPS task for clingo's multi-shot solving: the rules of
% llmmap.execute.executor, one step at a time.  The facts come from llmmap.plan.optimal:
%   action(A)  uses(A,H)  pre(A,F)  add(A,F)  del(A,F)  init(F)  goal(F)
%   xdel(A,C)  xuse(B,C)   A deletes a fact that B needs or adds (clash group C)
%   mutex(F,G)    F and G never hold together (redundant)
%   eo(G)  member(G,F)   exactly one fact of group G holds (redundant)
% Facts are fluents only: static preconditions hold throughout and are left out.

#program base.
holds(F,0) :- init(F).
hand(H) :- uses(_,H).
#show occ/2.

#program step(t).
% Only actions whose preconditions may hold are grounded, so early steps stay small.
{ occ(A,t) } :- action(A), holds(F,t-1) : pre(A,F).

% Effects: delete then add; an added fact stays, an untouched fact persists.
gone(F,t) :- occ(A,t), del(A,F).
holds(F,t) :- occ(A,t), add(A,F).
holds(F,t) :- holds(F,t-1), not gone(F,t).

% A hand does at most one action per step; a joint skill uses both hands.
:- hand(H), 2 { occ(A,t) : uses(A,H) }.

% No action deletes what another of the step needs or adds.  Only pairs that may meet are
% listed: actions that share a hand never do, nor do actions with mutex preconditions.
clash(C,t) :- occ(B,t), xuse(B,C).
:- occ(A,t), xdel(A,C), clash(C,t).

% Invariants, true in every reachable state: they only prune the search.  Binary clauses
% propagate better than one at-most-one aggregate per group.
:- mutex(F,G), holds(F,t), holds(G,t).
:- eo(G), { holds(F,t) : member(G,F) } 0.

% Steps past the horizon asked for stay empty.
#external idle(t).
:- idle(t), occ(_,t).

#program sequential(t).
:- 2 { occ(A,t) : action(A) }.

#program check(t).
#external query(t).
:- query(t), goal(F), not holds(F,t).

#program fewest(h).
#minimize { 1,A,T : occ(A,T), T <= h }.
