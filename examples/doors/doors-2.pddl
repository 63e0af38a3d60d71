; Doors with two doors (the problem of the example in docs/design.md).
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
