; Bimanual robot domain of LLM+MAP (Chu et al.), Tables I and II, for any number of hands.
;
; The hands are objects of the problem, as many as the robot cell has (the paper's NICOL
; robot: left and right); the table is cut into areas, and each hand reaches some of them
; (arm_access).  Every graspable or bulky object is, at any moment, at exactly one point
; (lying there or held there by a hand), held above another object, or resting on or in
; another object.  Knowing that point lets every skill delete the old location without
; quantified effects, so the domain stays plain STRIPS with typing and any PDDL planner
; accepts it.
;
; Skills that name a hand (?h) occupy that hand for one step; the joint skills co_hold and
; co_move_to name two hands first (?h1 ?h2), a pair the problem lists as partners (once per
; unordered pair of distinct hands), and occupy both; both must reach the object's area.
; Parameters beyond the paper's (points and areas) are the "verification parameters" of
; Table II: they let a precondition check where things are.

(define (domain bimanual)
  (:requirements :strips :typing)
  (:types hand area point object)

  (:predicates
    ; Table I, properties
    (control ?h - hand)               ; the agent may command this hand
    (available ?h - hand)             ; the hand is empty and free to act
    (is_graspable ?o - object)        ; one hand can pick it up (cleared once it rests on a pile)
    (is_free ?o - object)             ; nothing on it, nothing held over it, not held by one hand
    (is_releasable ?p - point)        ; an object may be let go at this point
    (is_accessible ?p - point)        ; a hand may bring an object to this point
    ; Table I, relationships
    (arm_at ?h - hand ?a - area)      ; the area in front of which the arm is mounted
    (arm_access ?h - hand ?a - area)  ; the hand reaches this area
    (partners ?h1 - hand ?h2 - hand)  ; two distinct hands that may do a joint skill together
    (lifting ?o - object ?h - hand)   ; the hand holds the object up
    (object_at_area ?o - object ?a - area)
    (object_at_point ?o - object ?p - point)
    (point_at ?p - point ?a - area)
    ; what the task families need beyond Table I
    (is_container ?o - object)        ; a cup or a bowl: takes water or fruit
    (is_bulky ?o - object)            ; too big for one hand: slid by one, lifted only by two
    (has_water ?o - object)
    (above ?o1 - object ?o2 - object) ; o1 is held right over o2, ready to be placed
    (on ?o1 - object ?o2 - object)    ; o1 rests on (a block) or in (a bowl) o2
  )

  (:action grasp
    :parameters (?h - hand ?o - object ?p - point ?a - area)
    :precondition (and (control ?h) (available ?h) (is_graspable ?o) (is_free ?o)
                       (object_at_point ?o ?p) (point_at ?p ?a)
                       (object_at_area ?o ?a) (arm_access ?h ?a))
    :effect (and (lifting ?o ?h) (not (available ?h)) (not (is_free ?o))))

  (:action move_to
    :parameters (?h - hand ?o - object ?from - point ?froma - area ?to - point ?toa - area)
    :precondition (and (control ?h) (lifting ?o ?h) (is_graspable ?o)
                       (object_at_point ?o ?from) (point_at ?from ?froma) (object_at_area ?o ?froma)
                       (is_accessible ?to) (point_at ?to ?toa) (arm_access ?h ?toa))
    :effect (and (not (object_at_point ?o ?from)) (not (object_at_area ?o ?froma))
                 (object_at_point ?o ?to) (object_at_area ?o ?toa)))

  (:action release
    :parameters (?h - hand ?o - object ?p - point ?a - area)
    :precondition (and (control ?h) (lifting ?o ?h) (is_graspable ?o)
                       (object_at_point ?o ?p) (point_at ?p ?a) (is_releasable ?p))
    :effect (and (not (lifting ?o ?h)) (available ?h) (is_free ?o)))

  ; Sliding leaves the object lying at the target, so it must be a point where it may stay.
  (:action push
    :parameters (?h - hand ?o - object ?from - point ?froma - area ?to - point ?toa - area)
    :precondition (and (control ?h) (available ?h) (is_bulky ?o) (is_free ?o)
                       (object_at_point ?o ?from) (point_at ?from ?froma) (object_at_area ?o ?froma)
                       (arm_access ?h ?froma) (arm_access ?h ?toa)
                       (is_accessible ?to) (is_releasable ?to) (point_at ?to ?toa))
    :effect (and (not (object_at_point ?o ?from)) (not (object_at_area ?o ?froma))
                 (object_at_point ?o ?to) (object_at_area ?o ?toa)))

  (:action pour
    :parameters (?h - hand ?o1 - object ?o2 - object ?a - area)
    :precondition (and (control ?h) (lifting ?o1 ?h) (has_water ?o1) (is_container ?o2)
                       (object_at_area ?o1 ?a) (object_at_area ?o2 ?a))
    :effect (and (not (has_water ?o1)) (has_water ?o2)))

  (:action move_above
    :parameters (?h - hand ?o1 - object ?o2 - object ?from - point ?froma - area ?a - area)
    :precondition (and (control ?h) (lifting ?o1 ?h) (is_graspable ?o1)
                       (object_at_point ?o1 ?from) (point_at ?from ?froma) (object_at_area ?o1 ?froma)
                       (is_free ?o2) (object_at_area ?o2 ?a) (arm_access ?h ?a))
    :effect (and (not (object_at_point ?o1 ?from)) (not (object_at_area ?o1 ?froma))
                 (object_at_area ?o1 ?a) (above ?o1 ?o2) (not (is_free ?o2))))

  ; Stacking: the block below stays covered and the placed one stays put.
  (:action place
    :parameters (?h - hand ?o1 - object ?o2 - object ?a - area)
    :precondition (and (control ?h) (lifting ?o1 ?h) (above ?o1 ?o2)
                       (object_at_area ?o1 ?a) (object_at_area ?o2 ?a))
    :effect (and (not (lifting ?o1 ?h)) (available ?h) (not (above ?o1 ?o2))
                 (on ?o1 ?o2) (is_free ?o1) (not (is_graspable ?o1))))

  ; Putting into a container: the container stays open for the next object.
  (:action place_in
    :parameters (?h - hand ?o1 - object ?o2 - object ?a - area)
    :precondition (and (control ?h) (lifting ?o1 ?h) (above ?o1 ?o2) (is_container ?o2)
                       (object_at_area ?o1 ?a) (object_at_area ?o2 ?a))
    :effect (and (not (lifting ?o1 ?h)) (available ?h) (not (above ?o1 ?o2))
                 (on ?o1 ?o2) (is_free ?o2) (not (is_graspable ?o1))))

  ; The joint skills name their two hands first; partners lists each unordered pair once.
  (:action co_hold
    :parameters (?h1 - hand ?h2 - hand ?o - object ?p - point ?a - area)
    :precondition (and (partners ?h1 ?h2) (control ?h1) (control ?h2)
                       (available ?h1) (available ?h2)
                       (is_bulky ?o) (is_free ?o) (object_at_point ?o ?p) (point_at ?p ?a)
                       (object_at_area ?o ?a) (arm_access ?h1 ?a) (arm_access ?h2 ?a))
    :effect (and (lifting ?o ?h1) (lifting ?o ?h2) (not (available ?h1))
                 (not (available ?h2)) (not (is_free ?o))))

  (:action co_move_to
    :parameters (?h1 - hand ?h2 - hand ?o - object
                 ?from - point ?froma - area ?to - point ?toa - area)
    :precondition (and (partners ?h1 ?h2) (lifting ?o ?h1) (lifting ?o ?h2)
                       (object_at_point ?o ?from) (point_at ?from ?froma) (object_at_area ?o ?froma)
                       (is_accessible ?to) (point_at ?to ?toa)
                       (arm_access ?h1 ?toa) (arm_access ?h2 ?toa))
    :effect (and (not (object_at_point ?o ?from)) (not (object_at_area ?o ?froma))
                 (object_at_point ?o ?to) (object_at_area ?o ?toa)))
)
