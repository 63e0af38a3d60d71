; Timed Doors: the paper's Doors with several robots whose moves take the time their paths
; take at their top speed. A robot on a door's button opens it for good after a few seconds;
; every move avoids each door where it stands and every other robot, at every moment.
(define (domain timed-doors)
  (:requirements :typing :object-fluents :durative-actions :motion-constraints)
  (:types robot door - movable
          robot-conf door-conf - configuration)
  (:functions (pose ?r - robot) - robot-conf
              (door-pose ?d - door) - door-conf
              (open-pose ?d - door) - door-conf
              (button ?d - door) - robot-conf)
  (:durative-action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :duration (= ?duration (motion-time))
    :condition (and (at start (= (pose ?r) ?from))
                    (over all (path ?r ?from ?to
                                    :avoid (forall (?d - door) (?d (door-pose ?d)))
                                           (forall (?o - robot) (?o (pose ?o))))))
    :effect (at end (assign (pose ?r) ?to)))
  ; the robot stays on the button while the door slides into its pocket
  (:durative-action open
    :parameters (?r - robot ?d - door)
    :duration (= ?duration 2)
    :condition (and (at start (= (pose ?r) (button ?d)))
                    (over all (= (pose ?r) (button ?d))))
    :effect (at end (assign (door-pose ?d) (open-pose ?d)))))
