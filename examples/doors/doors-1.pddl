; Doors with one door: press b0 to open d0, then drive to g.
(define (problem doors-1)
  (:domain doors)
  (:map "doors-1.yaml")
  (:objects r1 - robot d0 - door s g b0 - robot-conf c0 o0 - door-conf)
  (:init
    (= (pose r1) s)
    (= (door-pose d0) c0)
    (= (open-pose d0) o0)
    (= (button d0) b0))
  (:goal (visited g)))
