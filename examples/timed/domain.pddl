; Timed: robots whose moves take the time their paths take at their top speeds, doors that
; stay open only while a robot holds their button, and robots that move at once.
(define (domain timed)
  (:requirements :typing :negative-preconditions :object-fluents :durative-actions
                 :motion-constraints :timed-initial-literals)
  (:types robot door - movable robot-conf door-conf - configuration)
  (:predicates (open ?d - door))
  (:functions
    (pose ?r - robot) - robot-conf
    (door-pose ?d - door) - door-conf
    (button ?d - door) - robot-conf)
  ; a move lasts as long as its path takes; a closed door and every other robot (where it
  ; stands, or where its own move takes it) are in the way
  (:durative-action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :duration (= ?duration (motion-time))
    :condition (and (at start (= (pose ?r) ?from))
                    (over all
                          (path ?r ?from ?to :avoid (forall (?d - door)
                                                            (when (not (open ?d))
                                                                  (?d (door-pose ?d))))
                                (forall (?o - robot) (?o (pose ?o))))))
    :effect (at end (assign (pose ?r) ?to)))
  ; the door is open while a robot stands on its button, 30 s at a time
  (:durative-action hold
    :parameters (?r - robot ?d - door)
    :duration (= ?duration 30)
    :condition (and (at start (= (pose ?r) (button ?d))) (over all (= (pose ?r) (button ?d))))
    :effect (and (at start (open ?d)) (at end (not (open ?d))))))
