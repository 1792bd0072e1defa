; Counters that count up and down between 0 and a bound max_int
; (after the IPC 2023 numeric domain "counters").  The goals ask for an
; order between the counters' values.
(define (domain counters)
  (:requirements :strips :typing :numeric-fluents)
  (:types counter - object)
  (:functions
    (value ?c - counter)
    (max_int))

  (:action increment
    :parameters (?c - counter)
    :precondition (<= (+ (value ?c) 1) (max_int))
    :effect (increase (value ?c) 1))

  (:action decrement
    :parameters (?c - counter)
    :precondition (>= (value ?c) 1)
    :effect (decrease (value ?c) 1))

  (:action increase_by_two
    :parameters (?c - counter)
    :precondition (<= (+ (value ?c) 2) (max_int))
    :effect (increase (value ?c) 2)))
