; Maze (after the paper's section 5): a robot visits targets in a maze whose
; passages are blocked by sliding doors. Opening a door is a motion of its own:
; the door slides from where it is into its pocket in the wall, so `open` carries
; a path constraint for the door, which must not sweep through the robot or
; another door. Any door can be opened at any time; only some are worth opening.
(define (domain maze)
  (:requirements :typing :object-fluents :motion-constraints)
  (:types robot door - movable robot-conf door-conf - configuration)
  (:predicates (visited ?c - robot-conf))
  (:functions
    (pose ?r - robot) - robot-conf
    (door-pose ?d - door) - door-conf
    (open-pose ?d - door) - door-conf)

  ; Drive from one configuration to another around the doors, wherever they are.
  (:action move
    :parameters (?r - robot ?from ?to - robot-conf)
    :precondition (and (= (pose ?r) ?from)
                       (path ?r ?from ?to :avoid (forall (?d - door) (?d (door-pose ?d)))))
    :effect (and (assign (pose ?r) ?to) (visited ?to)))

  ; Slide a door from its current pose to its open pose. The door itself is
  ; skipped in the second `forall`: a movable is never an obstacle to itself.
  (:action open
    :parameters (?d - door ?from ?to - door-conf)
    :precondition (and (= (door-pose ?d) ?from)
                       (= (open-pose ?d) ?to)
                       (path ?d ?from ?to :avoid (forall (?r - robot) (?r (pose ?r)))
                             (forall (?o - door) (?o (door-pose ?o)))))
    :effect (assign (door-pose ?d) ?to)))
