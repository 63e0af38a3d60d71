; A 60 x 40 m maze with three closed doors. The robot starts in the west wing
; (s, with c0) and must visit c1 and c3. c1 lies behind d0, but the wing behind
; d1 also leads round to it; c3 lies behind d2, inside that wing. So d2 and one
; of d0, d1 must be opened; c2 needs no further door.
(define (problem maze-3)
  (:domain maze)
  (:map "maze.yaml")
  (:objects r1 - robot
            d0 d1 d2 - door
            s c0 c1 c2 c3 - robot-conf
            d0-closed d0-open d1-closed d1-open d2-closed d2-open - door-conf)
  (:init
    (= (pose r1) s)
    (= (door-pose d0) d0-closed)
    (= (open-pose d0) d0-open)
    (= (door-pose d1) d1-closed)
    (= (open-pose d1) d1-open)
    (= (door-pose d2) d2-closed)
    (= (open-pose d2) d2-open))
  (:goal (and (visited c1) (visited c3))))
