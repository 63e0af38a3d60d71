; Doors with four doors in a row: the shortest plan opens each in turn (9 steps).
(define (problem doors-4)
  (:domain doors)
  (:map "doors-4.yaml")
  (:objects r1 - robot
            d0 d1 d2 d3 - door
            s g b0 b1 b2 b3 - robot-conf
            c0 o0 c1 o1 c2 o2 c3 o3 - door-conf)
  (:init
    (= (pose r1) s)
    (= (door-pose d0) c0)
    (= (open-pose d0) o0)
    (= (button d0) b0)
    (= (door-pose d1) c1)
    (= (open-pose d1) o1)
    (= (button d1) b1)
    (= (door-pose d2) c2)
    (= (open-pose d2) o2)
    (= (button d2) b2)
    (= (door-pose d3) c3)
    (= (open-pose d3) o3)
    (= (button d3) b3))
  (:goal (visited g)))
