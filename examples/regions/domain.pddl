; Park: a robot drives to any free spot of a dock; the spots are drawn from a region of
; the map manifest, not listed.
(define (domain park)
  (:requirements :typing :object-fluents :existential-preconditions :motion-constraints)
  (:types robot - movable robot-conf - configuration)
  (:predicates (in-dock ?c - robot-conf))
  (:functions (pose ?r - robot) - robot-conf)
  (:action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from) (path ?r ?from ?to))
    :effect (assign (pose ?r) ?to)))
