; Doors (the paper's section 5; the example of docs/design.md): a robot drives through a row
; of rooms. Each door is opened by standing on its button; every move must find a
; collision-free path that avoids each door where it currently is.
(define (domain doors)
  (:requirements :typing :object-fluents :motion-constraints)
  (:types robot door - movable robot-conf door-conf - configuration)
  (:predicates (visited ?c - robot-conf))
  (:functions
    (pose ?r - robot) - robot-conf
    (door-pose ?d - door) - door-conf
    (open-pose ?d - door) - door-conf
    (button ?d - door) - robot-conf)
  (:action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from)
                       (path ?r ?from ?to :avoid (forall (?d - door) (?d (door-pose ?d)))))
    :effect (and (assign (pose ?r) ?to) (visited ?to)))
  (:action open
    :parameters (?r - robot ?d - door)
    :precondition (= (pose ?r) (button ?d))
    :effect (assign (door-pose ?d) (open-pose ?d))))
