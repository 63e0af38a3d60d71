; Carry b1 from p1 to d. The way from k1 to kd runs through p1, where b1 stands until it is
; put down: only the `when` in carry's `:avoid` lets the robot through while it holds b1.
(define (problem carry-b1)
  (:domain carry)
  (:map "carry.yaml")
  (:objects r1 - robot b0 b1 b2 - box s k1 kd - robot-conf p0 p1 p2 d - box-conf)
  (:init
    (= (pose r1) s)
    (hand-empty r1)
    (= (box-pose b0) p0)
    (= (box-pose b1) p1)
    (= (box-pose b2) p2)
    (reaches k1 p1)
    (reaches kd d))
  (:goal (= (box-pose b1) d)))
