% The arms-cross rule of llmmap.plan.parallel on top of steps.lp (added only under `safe`).
% Facts from llmmap.plan.arms:
%   tpt(K,P)  tref(K,O)       class K works at point P / at the place of thing O
%   tptm(A,P) trefm(A,O)      the same for one member A of a class (through sel/2)
%   shared(K)                 class K occupies several of the rule's hands (a joint skill)
%   placed(F,O,P) rests(F,O,O2)   fluent F: O lies or is held at P / rests on or above O2
%   placed0(O,P)  rests0(O,O2)    the same, true throughout
%   below(H1,H2)              H1 is mounted right of H2 (lower y)
%   close(P,Q)                a lower hand at P and an upper one at Q are closer than the clearance
%   sees(H,P)                 hand H may work at a thing lying at P (its areas)

#program step(t).
% Where each thing needed is at the start of step t: its point, or that of what it rests on.
where(O,P,t-1) :- placed(F,O,P), holds(F,t-1).
where(O,P,t-1) :- placed0(O,P).
% A thing rests on (or is held above) another: one atom for both facts keeps the rules few.
sup(O,O2,t-1) :- rests(F,O,O2), holds(F,t-1).
where(O,P,t-1) :- sup(O,O2,t-1), where(O2,P,t-1).
where(O,P,t-1) :- rests0(O,O2), where(O2,P,t-1).

% The points each hand works at in step t.
touch(H,P,t) :- occ(K,t), tpt(K,P), uses(K,H).
works(H,O,t) :- occ(K,t), tref(K,O), uses(K,H).
touch(H,P,t) :- sel(A,t), mem(K,A), tptm(A,P), uses(K,H).
works(H,O,t) :- sel(A,t), mem(K,A), trefm(A,O), uses(K,H).
touch(H,P,t) :- works(H,O,t), where(O,P,t-1), sees(H,P).
joint(H1,H2,t) :- occ(K,t), shared(K), uses(K,H1), uses(K,H2), below(H1,H2).

% Two hands doing different actions keep apart along y, in mount order.
:- below(H1,H2), close(P,Q), touch(H1,P,t), touch(H2,Q,t), not joint(H1,H2,t).
