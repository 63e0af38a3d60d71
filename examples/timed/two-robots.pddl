; r1 and r2 swap the ends of a corridor too narrow to pass in, but for a bay at its middle:
; r1 waits in the bay while r2 goes by.
(define (problem two-robots)
  (:domain timed)
  (:map "two-robots.yaml")
  (:objects r1 r2 - robot w e bay - robot-conf)
  (:init
    (= (pose r1) w)
    (= (pose r2) e))
  (:goal (and (= (pose r1) e) (= (pose r2) w))))
