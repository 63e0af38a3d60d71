; Fetch: a robot picks a box, carries it (`:carry`) to another room and puts it down. The
; carried box rides at its grasp, so every carrying motion checks the robot and the box
; together against the walls.
(define (domain fetch)
  (:requirements :typing :negative-preconditions :object-fluents :motion-constraints)
  (:types robot box - movable chair - box robot-conf box-conf - configuration)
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
  ; the held box moves with the robot; every other box is an obstacle
  (:action carry
    :parameters (?r - robot ?b - box ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from)
                       (holding ?r ?b)
                       (path ?r ?from ?to :carry (?b)
                             :avoid (forall (?o - box)
                                            (when (not (holding ?r ?o)) (?o (box-pose ?o))))))
    :effect (assign (pose ?r) ?to))
  (:action place
    :parameters (?r - robot ?b - box ?c - robot-conf ?p - box-conf)
    :precondition (and (= (pose ?r) ?c) (holding ?r ?b) (reaches ?c ?p))
    :effect (and (not (holding ?r ?b)) (hand-empty ?r) (assign (box-pose ?b) ?p))))
