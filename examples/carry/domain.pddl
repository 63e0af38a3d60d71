; Carry: a robot picks a box it reaches, carries it and puts it down where it reaches.
(define (domain carry)
  (:requirements :typing :negative-preconditions :object-fluents :motion-constraints)
  (:types robot box - movable robot-conf box-conf - configuration)
  (:predicates
    (holding ?r - robot ?b - box)
    (hand-empty ?r - robot)
    (reaches ?c - robot-conf ?p - box-conf))
  (:functions (pose ?r - robot) - robot-conf (box-pose ?b - box) - box-conf)
  (:action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from)
                       (hand-empty ?r)
                       (path ?r ?from ?to :avoid (forall (?b - box) (?b (box-pose ?b)))))
    :effect (assign (pose ?r) ?to))
  (:action pick
    :parameters (?r - robot ?b - box ?c - robot-conf ?p - box-conf)
    :precondition (and (= (pose ?r) ?c) (= (box-pose ?b) ?p) (reaches ?c ?p) (hand-empty ?r))
    :effect (and (holding ?r ?b) (not (hand-empty ?r))))
  ; the held box is no obstacle to its carrier; every other box is
  (:action carry
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from)
                       (not (hand-empty ?r))
                       (path ?r ?from ?to :avoid (forall (?b - box)
                                                         (when (not (holding ?r ?b))
                                                               (?b (box-pose ?b))))))
    :effect (assign (pose ?r) ?to))
  (:action place
    :parameters (?r - robot ?b - box ?c - robot-conf ?p - box-conf)
    :precondition (and (= (pose ?r) ?c) (holding ?r ?b) (reaches ?c ?p))
    :effect (and (not (holding ?r ?b)) (hand-empty ?r) (assign (box-pose ?b) ?p))))
