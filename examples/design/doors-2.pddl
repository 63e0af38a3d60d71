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

(define (problem doors-2)
  (:domain doors)
  (:map "doors-2.yaml")
  (:objects r1 - robot d0 d1 - door s g b0 b1 - robot-conf c0 o0 c1 o1 - door-conf)
  (:init
    (= (pose r1) s)
    (= (door-pose d0) c0)
    (= (open-pose d0) o0)
    (= (button d0) b0)
    (= (door-pose d1) c1)
    (= (open-pose d1) o1)
    (= (button d1) b1))
  (:goal (visited g)))
